// Geometric nested dissection (see spd_solver.h).

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>
#include <vector>

#include "rgnf/errors.h"
#include "rgnf/linalg/spd_solver.h"
#include "linalg/dissection.h"

namespace rgnf {
namespace {
// Parts of at least kSearchSize vertices try kDirections plane normals (the axes and the cube's
// face diagonals; the four body diagonals as well gained 1% in flops on armadillo x16 for 40% more
// time, the body diagonals instead of the face diagonals lost 10%) at kThresholds quantiles in [kQuantileLo, kQuantileHi] of a sample of kSample projections;
// smaller parts try the three axes at the median. Parts of at least kPiecesMin vertices are
// checked for falling apart into connected pieces.
constexpr Index kSearchSize = 2048;
constexpr int kDirections = 9;
constexpr int kThresholds = 5;
constexpr double kQuantileLo = 0.38, kQuantileHi = 0.62;
constexpr Index kSample = 1024;
constexpr Index kPiecesMin = 1024;
constexpr int kSmallDirections = 3;
constexpr float kR2 = 0.70710678f;
constexpr float kDirection[kDirections][3] = {{1, 0, 0},      {0, 1, 0},     {0, 0, 1},
                                              {kR2, kR2, 0},  {kR2, -kR2, 0}, {kR2, 0, kR2},
                                              {kR2, 0, -kR2}, {0, kR2, kR2},  {0, kR2, -kR2}};

inline float dot(const float* c, const float* d) { return c[0] * d[0] + c[1] * d[1] + c[2] * d[2]; }

/// Position along the cut direction with the vertex id as tie-break: a total order.
struct Key {
  float p;
  int id;
  bool operator<(const Key& o) const { return p != o.p ? p < o.p : id < o.id; }
};
}  // namespace

namespace detail {

Graph symmetric_adjacency(const SparseMatrixd& A) {
  const Index n = A.rows();
  const int* outer = A.outerIndexPtr();
  const int* inner = A.innerIndexPtr();
  Graph g;
  g.xadj.assign(static_cast<size_t>(n) + 1, 0);
  for (Index c = 0; c < n; ++c)
    for (int k = outer[c]; k < outer[c + 1]; ++k)
      if (inner[k] != c) {
        ++g.xadj[inner[k] + 1];
        ++g.xadj[c + 1];
      }
  for (Index v = 0; v < n; ++v) g.xadj[v + 1] += g.xadj[v];
  g.adj.resize(static_cast<size_t>(g.xadj[n]));
  std::vector<int> fill(g.xadj.begin(), g.xadj.end() - 1);
  for (Index c = 0; c < n; ++c)
    for (int k = outer[c]; k < outer[c + 1]; ++k)
      if (inner[k] != c) {
        g.adj[fill[inner[k]]++] = static_cast<int>(c);
        g.adj[fill[c]++] = inner[k];
      }
  return g;
}

}  // namespace detail

std::vector<int> geometric_nested_dissection(const SparseMatrixd& A, const RowMatrixX3d& points, Index leaf_size) {
  if (points.rows() != A.rows()) {
    throw InvalidInputError("geometric_nested_dissection: " + std::to_string(points.rows()) + " points for " +
                            std::to_string(A.rows()) + " unknowns");
  }
  return detail::geometric_dissection(detail::symmetric_adjacency(A), points, leaf_size);
}

std::vector<int> detail::geometric_dissection(const Graph& g, const RowMatrixX3d& points, Index leaf_size) {
  const Index n = points.rows();
  leaf_size = std::max<Index>(leaf_size, 1);
  const std::vector<int>& deg = g.xadj;
  const std::vector<int>& adj = g.adj;

  // Per vertex: float coordinates and the farthest reach of a matrix neighbour (slightly enlarged
  // for rounding). A vertex can have a neighbour across a plane c · d = t only if |c · d - t| <=
  // reach: only that slab is examined for separator vertices. (A vertex missed by rounding would
  // only cost fill, never correctness: any order is a valid permutation.)
  struct Node {
    float c[3];
    float reach;
    int id;
  };
  std::vector<float> coord(static_cast<size_t>(n) * 3);
  std::vector<Node> nodes(static_cast<size_t>(n));
  for (Index v = 0; v < n; ++v)
    for (int a = 0; a < 3; ++a) coord[3 * v + a] = static_cast<float>(points(v, a));
  for (Index v = 0; v < n; ++v) {
    Node& node = nodes[v];
    node.id = static_cast<int>(v);
    for (int a = 0; a < 3; ++a) node.c[a] = coord[3 * v + a];
    double r2 = 0.0;
    for (int k = deg[v]; k < deg[v + 1]; ++k) {
      double d2 = 0.0;
      for (int a = 0; a < 3; ++a) {
        const double x = static_cast<double>(coord[3 * adj[k] + a]) - node.c[a];
        d2 += x * x;
      }
      r2 = std::max(r2, d2);
    }
    const double scale = std::abs(node.c[0]) + std::abs(node.c[1]) + std::abs(node.c[2]);
    node.reach = static_cast<float>(std::sqrt(r2) * (1.0 + 1e-5) + 1e-6 * scale);
  }
  // c · d of the current part's vertices by vertex id, NaN elsewhere: "w is in the part" is then
  // read from the same cache line as its position (vertices leave the part once it is split).
  constexpr float kNotInPart = std::numeric_limits<float>::quiet_NaN();
  std::vector<float> proj(static_cast<size_t>(n), kNotInPart);
  std::vector<Key> sample;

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
    if (size >= kPiecesMin) {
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
    // The cut: a plane p(v) = c_v · d = t for one of kDirections directions and a threshold t at
    // one of the sampled quantiles; sides by the key (p, id), a total order, so both are non-empty.
    // Each candidate is scored by its exact separator size (one pass over the part; only vertices
    // within their neighbour reach of the plane are examined) and balance: for surfaces the
    // coordinate axes are often far from the thinnest cut, and the top separators dominate the
    // factorisation's flops (their dense blocks are cubic in the separator size).
    const int ndirs = size >= kSearchSize ? kDirections : kSmallDirections;
    const int nthr = size >= kSearchSize ? kThresholds : 1;
    float best_d[3] = {1.0f, 0.0f, 0.0f};
    Key best_t{0.0f, 0};
    double best_score = -1.0;
    int best_cut = 0;
    for (int di = 0; di < ndirs; ++di) {
      const float* d = kDirection[di];
      for (Index k = p.begin; k < p.end; ++k) proj[nodes[k].id] = dot(nodes[k].c, d);
      // Thresholds from a sample's quantiles (exact balance is counted below).
      sample.clear();
      const Index stride = std::max<Index>(1, size / kSample);
      for (Index k = p.begin; k < p.end; k += stride) sample.push_back({proj[nodes[k].id], nodes[k].id});
      Key t[kThresholds];
      auto quantile = [&](double q) { return std::min(sample.size() - 1, static_cast<size_t>(q * static_cast<double>(sample.size()))); };
      if (nthr == 1) {
        // The median alone: selection, not a sort (small parts sample all their vertices). Keys
        // are a total order, so this is the element the sort would put there.
        std::nth_element(sample.begin(), sample.begin() + quantile(0.5), sample.end());
        t[0] = sample[quantile(0.5)];
      } else {
        std::sort(sample.begin(), sample.end());
        for (int j = 0; j < nthr; ++j) t[j] = sample[quantile(kQuantileLo + (kQuantileHi - kQuantileLo) * j / (nthr - 1))];
      }
      Index sizes[kThresholds] = {}, counts[kThresholds][2] = {};
      for (Index k = p.begin; k < p.end; ++k) {
        const Node& node = nodes[k];
        const Key key{proj[node.id], node.id};
        unsigned open = 0, side_bits = 0;  // thresholds whose slab holds the node; its sides
        for (int j = 0; j < nthr; ++j) {
          const bool right_side = !(key < t[j]);
          sizes[j] += !right_side;
          side_bits |= static_cast<unsigned>(right_side) << j;
          if (std::abs(key.p - t[j].p) <= node.reach) open |= 1u << j;
        }
        for (int e = deg[node.id]; e < deg[node.id + 1] && open != 0; ++e) {
          const int w = adj[e];
          const float pw = proj[w];
          if (pw != pw) continue;  // not in this part
          const Key kw{pw, w};
          for (unsigned m = open; m != 0; m &= m - 1) {
            const int j = __builtin_ctz(m);
            const unsigned wside = kw < t[j] ? 0u : 1u;
            if (wside != ((side_bits >> j) & 1u)) {
              ++counts[j][(side_bits >> j) & 1u];
              open &= ~(1u << j);
            }
          }
        }
      }
      for (int j = 0; j < nthr; ++j) {
        if (sizes[j] == 0 || sizes[j] == size) continue;
        const double a = static_cast<double>(sizes[j]) / static_cast<double>(size);
        const Index sep_size = std::min(counts[j][0], counts[j][1]);
        const double score = static_cast<double>(sep_size + 1) / (4.0 * a * (1.0 - a));
        if (best_score < 0.0 || score < best_score) {
          best_score = score;
          std::copy(d, d + 3, best_d);
          best_t = t[j];
          best_cut = counts[j][0] <= counts[j][1] ? 0 : 1;  // the separator is the smaller boundary
        }
      }
    }
    if (best_score < 0.0) {  // every sampled threshold left a side empty: split at the median key
      for (Index k = p.begin; k < p.end; ++k) proj[nodes[k].id] = dot(nodes[k].c, best_d);
      sample.clear();
      for (Index k = p.begin; k < p.end; ++k) sample.push_back({proj[nodes[k].id], nodes[k].id});
      std::nth_element(sample.begin(), sample.begin() + size / 2, sample.end());
      best_t = sample[size / 2];
      best_cut = 0;
    } else {
      for (Index k = p.begin; k < p.end; ++k) proj[nodes[k].id] = dot(nodes[k].c, best_d);
    }
    auto side_of = [&](int v) { return Key{proj[v], v} < best_t ? 0 : 1; };
    left.clear();
    right.clear();
    sep.clear();
    for (Index k = p.begin; k < p.end; ++k) {
      const Node& node = nodes[k];
      const int side = side_of(node.id);
      bool boundary = false;
      if (side == best_cut && std::abs(proj[node.id] - best_t.p) <= node.reach) {
        for (int e = deg[node.id]; e < deg[node.id + 1] && !boundary; ++e) {
          const int w = adj[e];
          boundary = proj[w] == proj[w] && side_of(w) != side;
        }
      }
      if (boundary) sep.push_back(node);
      else if (side == 0) left.push_back(node);
      else right.push_back(node);
    }
    for (Index k = p.begin; k < p.end; ++k) proj[nodes[k].id] = kNotInPart;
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
