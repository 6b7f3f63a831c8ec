// Geometric nested dissection (see spd_solver.h).

#include <algorithm>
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

  // Work list of parts: vertices idx[begin, end) are to be written to perm[out, out + size).
  std::vector<int> idx(static_cast<size_t>(n));
  std::iota(idx.begin(), idx.end(), 0);
  std::vector<int> perm(static_cast<size_t>(n));
  std::vector<int> part(static_cast<size_t>(n), -1);  // part stamp: which split a vertex is in now
  std::vector<signed char> side(static_cast<size_t>(n), 0);
  struct Part {
    Index begin, end, out;
  };
  std::vector<Part> stack{{0, n, 0}};
  int stamp = 0;
  std::vector<int> left, right, sep;
  while (!stack.empty()) {
    const Part p = stack.back();
    stack.pop_back();
    const Index size = p.end - p.begin;
    if (size <= leaf_size) {
      std::copy(idx.begin() + p.begin, idx.begin() + p.end, perm.begin() + p.out);
      continue;
    }
    // Split at the median across each axis; keep the split with the smallest separator (the
    // boundary of the side with fewer boundary vertices).
    ++stamp;
    for (Index k = p.begin; k < p.end; ++k) part[idx[k]] = stamp;
    auto on_boundary = [&](int v) {
      for (int k = deg[v]; k < deg[v + 1]; ++k) {
        const int w = adj[k];
        if (part[w] == stamp && side[w] != side[v]) return true;
      }
      return false;
    };
    const Index mid = p.begin + size / 2;
    Index best_sep = -1;
    int best_axis = 0, cut = 0;
    // Small parts: only the longest bounding-box side (the separators that cost are the big ones).
    int first_axis = 0, last_axis = 2;
    if (size < kTryAllAxes) {
      Eigen::RowVector3d lo = points.row(idx[p.begin]), hi = lo;
      for (Index k = p.begin; k < p.end; ++k) {
        lo = lo.cwiseMin(points.row(idx[k]));
        hi = hi.cwiseMax(points.row(idx[k]));
      }
      (hi - lo).maxCoeff(&first_axis);
      last_axis = first_axis;
    }
    for (int axis = first_axis; axis <= last_axis; ++axis) {
      std::nth_element(idx.begin() + p.begin, idx.begin() + mid, idx.begin() + p.end,
                       [&](int a, int b) { return points(a, axis) < points(b, axis); });
      for (Index k = p.begin; k < p.end; ++k) side[idx[k]] = k < mid ? 0 : 1;
      Index boundary[2] = {0, 0};
      for (Index k = p.begin; k < p.end; ++k) boundary[side[idx[k]]] += on_boundary(idx[k]);
      const Index s = std::min(boundary[0], boundary[1]);
      if (best_sep < 0 || s < best_sep) {
        best_sep = s;
        best_axis = axis;
        cut = boundary[0] <= boundary[1] ? 0 : 1;
      }
    }
    if (best_axis != last_axis) {
      std::nth_element(idx.begin() + p.begin, idx.begin() + mid, idx.begin() + p.end,
                       [&](int a, int b) { return points(a, best_axis) < points(b, best_axis); });
      for (Index k = p.begin; k < p.end; ++k) side[idx[k]] = k < mid ? 0 : 1;
    }
    left.clear();
    right.clear();
    sep.clear();
    for (Index k = p.begin; k < p.end; ++k) {
      const int v = idx[k];
      if (side[v] == cut && on_boundary(v)) sep.push_back(v);
      else if (side[v] == 0) left.push_back(v);
      else right.push_back(v);
    }
    // Layout: [left][right][separator], the separator eliminated last.
    Index k = p.begin;
    for (int v : left) idx[k++] = v;
    for (int v : right) idx[k++] = v;
    for (int v : sep) idx[k++] = v;
    const Index nl = static_cast<Index>(left.size()), nr = static_cast<Index>(right.size());
    std::copy(sep.begin(), sep.end(), perm.begin() + p.out + nl + nr);
    if (nl + nr == 0) continue;
    if (nl > 0) stack.push_back({p.begin, p.begin + nl, p.out});
    if (nr > 0) stack.push_back({p.begin + nl, p.begin + nl + nr, p.out + nl});
  }
  return perm;
}

}  // namespace rgnf
