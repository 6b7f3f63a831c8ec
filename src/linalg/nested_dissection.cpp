// Geometric nested dissection (see spd_solver.h).

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>
#include <vector>

#include "rgnf/errors.h"
#include "rgnf/linalg/spd_solver.h"

namespace rgnf {
namespace {
constexpr Index kTryAllAxes = 2048;
}  // namespace

std::vector<int> geometric_nested_dissection(const SparseMatrixd& A, const RowMatrixX3d& points, Index leaf_size) {
  const Index n = A.rows();
  if (points.rows() != n) {
    throw InvalidInputError("geometric_nested_dissection: " + std::to_string(points.rows()) + " points for " +
                            std::to_string(n) + " unknowns");
  }
  leaf_size = std::max<Index>(leaf_size, 1);
  // Symmetric adjacency (CSR) from the lower triangle's pattern, diagonal dropped.
  std::vector<int> deg(static_cast<size_t>(n) + 1, 0);
  for (Index c = 0; c < n; ++c)
    for (int k = A.outerIndexPtr()[c]; k < A.outerIndexPtr()[c + 1]; ++k) {
      const int r = A.innerIndexPtr()[k];
      if (r != c) {
        ++deg[r + 1];
        ++deg[c + 1];
      }
    }
  for (Index v = 0; v < n; ++v) deg[v + 1] += deg[v];
  std::vector<int> adj(static_cast<size_t>(deg[n]));
  {
    std::vector<int> fill(deg.begin(), deg.end() - 1);
    for (Index c = 0; c < n; ++c)
      for (int k = A.outerIndexPtr()[c]; k < A.outerIndexPtr()[c + 1]; ++k) {
        const int r = A.innerIndexPtr()[k];
        if (r != c) {
          adj[fill[r]++] = static_cast<int>(c);
          adj[fill[c]++] = r;
        }
      }
  }

  // Per vertex: float coordinates and, per axis, the farthest reach of a matrix neighbour. A vertex
  // can have a neighbour across a plane x_axis = m only if |x_axis - m| <= reach: only that slab is
  // scanned for separator vertices, so a split costs a selection plus O(separator) neighbour checks.
  struct Node {
    float c[3];
    float reach[3];
    int id;
  };
  std::vector<float> coord(static_cast<size_t>(n) * 3);
  std::vector<Node> nodes(static_cast<size_t>(n));
  for (Index v = 0; v < n; ++v)
    for (int a = 0; a < 3; ++a) coord[3 * v + a] = static_cast<float>(points(v, a));
  for (Index v = 0; v < n; ++v) {
    Node& node = nodes[v];
    node.id = static_cast<int>(v);
    for (int a = 0; a < 3; ++a) {
      node.c[a] = coord[3 * v + a];
      float r = 0.0f;
      for (int k = deg[v]; k < deg[v + 1]; ++k) r = std::max(r, std::abs(coord[3 * adj[k] + a] - node.c[a]));
      node.reach[a] = r;
    }
  }

  // Work list of parts: nodes[begin, end) are to be written to perm[out, out + size).
  std::vector<int> perm(static_cast<size_t>(n));
  std::vector<int> part(static_cast<size_t>(n), -1);  // stamp of the part a vertex is in now
  struct Part {
    Index begin, end, out;
  };
  std::vector<Part> stack{{0, n, 0}};
  int stamp = 0;
  std::vector<Node> left, right, sep;
  std::vector<int> queue;
  while (!stack.empty()) {
    const Part p = stack.back();
    stack.pop_back();
    const Index size = p.end - p.begin;
    const auto first = nodes.begin() + p.begin, last = nodes.begin() + p.end;
    if (size <= leaf_size) {
      for (Index k = p.begin; k < p.end; ++k) perm[p.out + (k - p.begin)] = nodes[k].id;
      continue;
    }
    ++stamp;
    for (Index k = p.begin; k < p.end; ++k) part[nodes[k].id] = stamp;
    // A part that falls apart needs no separator: its connected pieces are ordered one after the
    // other (after a few cuts a real shape's halves are unions of limbs; a plane through all of
    // them would cost the sum of their cross-sections).
    {
      const int label_base = ++stamp;  // nodes of the part get labels label_base + piece
      int pieces = 0;
      queue.clear();
      for (Index k = p.begin; k < p.end; ++k) {
        const int seed = nodes[k].id;
        if (part[seed] != label_base - 1) continue;  // already labelled
        part[seed] = label_base + pieces;
        queue.push_back(seed);
        for (size_t q = queue.size() - 1; q < queue.size(); ++q) {
          const int v = queue[q];
          for (int e = deg[v]; e < deg[v + 1]; ++e) {
            const int w = adj[e];
            if (part[w] == label_base - 1) {
              part[w] = label_base + pieces;
              queue.push_back(w);
            }
          }
        }
        ++pieces;
      }
      stamp = label_base + pieces;  // later stamps never collide with these labels
      if (pieces > 1) {
        // Group the nodes by piece (stable counting sort) and order each piece on its own.
        std::vector<Index> count(static_cast<size_t>(pieces) + 1, 0);
        for (Index k = p.begin; k < p.end; ++k) ++count[part[nodes[k].id] - label_base + 1];
        for (int c = 0; c < pieces; ++c) count[c + 1] += count[c];
        left.assign(first, last);
        std::vector<Index> fill(count.begin(), count.end() - 1);
        for (const Node& node : left) nodes[p.begin + fill[part[node.id] - label_base]++] = node;
        for (int c = 0; c < pieces; ++c) {
          stack.push_back({p.begin + count[c], p.begin + count[c + 1], p.out + count[c]});
        }
        continue;
      }
      ++stamp;
      for (Index k = p.begin; k < p.end; ++k) part[nodes[k].id] = stamp;
    }
    // Sides by the key (coordinate, id), a total order: the median node splits without ties.
    const Index mid = p.begin + size / 2;
    int axis = 0;
    float median = 0.0f;
    int median_id = 0;
    auto split_at = [&](int a) {
      std::nth_element(first, nodes.begin() + mid, last, [a](const Node& x, const Node& y) {
        return x.c[a] != y.c[a] ? x.c[a] < y.c[a] : x.id < y.id;
      });
      axis = a;
      median = nodes[mid].c[a];
      median_id = nodes[mid].id;
    };
    auto side_of = [&](int v, float c) { return (c != median ? c < median : v < median_id) ? 0 : 1; };
    auto on_boundary = [&](const Node& node, int side) {
      if (std::abs(node.c[axis] - median) > node.reach[axis]) return false;
      for (int k = deg[node.id]; k < deg[node.id + 1]; ++k) {
        const int w = adj[k];
        if (part[w] == stamp && side_of(w, coord[3 * w + axis]) != side) return true;
      }
      return false;
    };
    auto boundary_counts = [&](Index counts[2]) {
      counts[0] = counts[1] = 0;
      for (Index k = p.begin; k < p.end; ++k) {
        const int side = k < mid ? 0 : 1;
        counts[side] += on_boundary(nodes[k], side);
      }
    };
    // Every axis for big parts (their separators cost the most), the longest side for small ones.
    int best_axis = 0, cut = 0;
    if (size >= kTryAllAxes) {
      Index best = -1;
      for (int a = 0; a < 3; ++a) {
        split_at(a);
        Index counts[2];
        boundary_counts(counts);
        const Index s = std::min(counts[0], counts[1]);
        if (best < 0 || s < best) {
          best = s;
          best_axis = a;
        }
      }
    } else {
      float lo[3] = {first->c[0], first->c[1], first->c[2]}, hi[3] = {lo[0], lo[1], lo[2]};
      for (auto it = first; it != last; ++it)
        for (int a = 0; a < 3; ++a) {
          lo[a] = std::min(lo[a], it->c[a]);
          hi[a] = std::max(hi[a], it->c[a]);
        }
      for (int a = 1; a < 3; ++a)
        if (hi[a] - lo[a] > hi[best_axis] - lo[best_axis]) best_axis = a;
    }
    if (axis != best_axis || size < kTryAllAxes) split_at(best_axis);
    {
      Index counts[2];
      boundary_counts(counts);
      cut = counts[0] <= counts[1] ? 0 : 1;  // the separator is the smaller boundary
    }
    left.clear();
    right.clear();
    sep.clear();
    for (Index k = p.begin; k < p.end; ++k) {
      const int side = k < mid ? 0 : 1;
      const Node& node = nodes[k];
      if (side == cut && on_boundary(node, side)) sep.push_back(node);
      else if (side == 0) left.push_back(node);
      else right.push_back(node);
    }
    // Layout: [left][right][separator], the separator eliminated last.
    Index k = p.begin;
    for (const Node& node : left) nodes[k++] = node;
    for (const Node& node : right) nodes[k++] = node;
    for (const Node& node : sep) nodes[k++] = node;
    const Index nl = static_cast<Index>(left.size()), nr = static_cast<Index>(right.size());
    for (size_t s = 0; s < sep.size(); ++s) perm[p.out + nl + nr + static_cast<Index>(s)] = sep[s].id;
    if (nl > 0) stack.push_back({p.begin, p.begin + nl, p.out});
    if (nr > 0) stack.push_back({p.begin + nl, p.begin + nl + nr, p.out + nl});
  }
  return perm;
}

}  // namespace rgnf
