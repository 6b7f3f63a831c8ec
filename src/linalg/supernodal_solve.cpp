// Triangular solves with a supernodal factor (see supernodal_solve.h).
//
// Why not cholmod_solve: with a few right-hand sides the solves are bound by the latency of
// reading the factor supernode by supernode, not by arithmetic. This code keeps a row's right-hand
// sides together, computes a supernode's off-diagonal update into a contiguous buffer before
// scattering it, reads every supernode front to back in both sweeps, and runs independent
// subtrees on both CPUs. Measured at 692k unknowns (armadillo x16's pattern, 3 right-hand sides,
// the two solvers interleaved in one process): 0.14 s against cholmod_solve's 0.20-0.22 s; on one
// thread 0.23-0.25 s.

#include "linalg/supernodal_solve.h"

#include <algorithm>
#include <numeric>

#include <tbb/parallel_for.h>

namespace rgnf::detail {
namespace {

// Subtrees are dealt to this many tasks, whatever the thread count: the split, and so the order
// of every sum, is a function of the factor's structure alone.
constexpr int kTasks = 4;
// Trees with fewer factor entries are solved in one pass (a task costs more than it saves).
constexpr double kParallelEntries = 2e6;

// The inner loops over a column's off-diagonal part, for K right-hand sides stored one after the
// other (u[c * m + i]). Named scalars, not an array: an array accumulator stays in memory and
// each step waits for the last one's store.
template <int K>
inline void axpys(const double* off, int m, const double* v, double* u) {
  static_assert(K >= 1 && K <= 4);
  const double v0 = v[0], v1 = K > 1 ? v[1] : 0.0, v2 = K > 2 ? v[2] : 0.0, v3 = K > 3 ? v[3] : 0.0;
  double* u0 = u;
  double* u1 = u + m;
  double* u2 = u + 2 * static_cast<std::ptrdiff_t>(m);
  double* u3 = u + 3 * static_cast<std::ptrdiff_t>(m);
#pragma omp simd
  for (int i = 0; i < m; ++i) {
    u0[i] += off[i] * v0;
    if constexpr (K > 1) u1[i] += off[i] * v1;
    if constexpr (K > 2) u2[i] += off[i] * v2;
    if constexpr (K > 3) u3[i] += off[i] * v3;
  }
}
template <int K>
inline void dots(const double* off, int m, const double* g, double* out) {
  static_assert(K >= 1 && K <= 4);
  const double* g0 = g;
  const double* g1 = g + m;
  const double* g2 = g + 2 * static_cast<std::ptrdiff_t>(m);
  const double* g3 = g + 3 * static_cast<std::ptrdiff_t>(m);
  double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
#pragma omp simd reduction(+ : s0, s1, s2, s3)
  for (int i = 0; i < m; ++i) {
    s0 += off[i] * g0[i];
    if constexpr (K > 1) s1 += off[i] * g1[i];
    if constexpr (K > 2) s2 += off[i] * g2[i];
    if constexpr (K > 3) s3 += off[i] * g3[i];
  }
  const double s[4] = {s0, s1, s2, s3};
  for (int c = 0; c < K; ++c) out[c] = s[c];
}

/// Like dots, with the right-hand sides interleaved (y[K * i + c]): a diagonal block's rows.
template <int K>
inline void interleaved_dots(const double* col, int m, const double* y, double* out) {
  static_assert(K >= 1 && K <= 4);
  double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
  for (int i = 0; i < m; ++i) {
    const double* yi = y + static_cast<std::ptrdiff_t>(K) * i;
    s0 += col[i] * yi[0];
    if constexpr (K > 1) s1 += col[i] * yi[1];
    if constexpr (K > 2) s2 += col[i] * yi[2];
    if constexpr (K > 3) s3 += col[i] * yi[3];
  }
  const double s[4] = {s0, s1, s2, s3};
  for (int c = 0; c < K; ++c) out[c] = s[c];
}

/// One supernode's sweeps for K right-hand sides interleaved by row (y[K * row + c]).
template <int K>
struct Sweeps {
  const SupernodalLayout& L;
  const double* x;
  double* y;

  /// Forward: solves the diagonal block, then subtracts the off-diagonal rows' update, from rows
  /// below col_end directly and from the others (the top columns) into delta.
  void forward(int s, int col_end, const int* top_index, double* delta, double* u) const {
    const int k0 = L.super[s], nscol = L.super[s + 1] - k0, nsrow = L.pi[s + 1] - L.pi[s], m = nsrow - nscol;
    const int* rows = L.s_rows + L.pi[s] + nscol;
    const double* block = x + L.px[s];
    std::fill(u, u + static_cast<std::ptrdiff_t>(K) * m, 0.0);
    for (int j = 0; j < nscol; ++j) {
      const double* col = block + static_cast<std::ptrdiff_t>(j) * nsrow;
      double* yj = y + static_cast<std::ptrdiff_t>(K) * (k0 + j);
      double v[K];
      for (int c = 0; c < K; ++c) v[c] = yj[c] = yj[c] / col[j];
      for (int i = j + 1; i < nscol; ++i) {
        double* yi = y + static_cast<std::ptrdiff_t>(K) * (k0 + i);
        for (int c = 0; c < K; ++c) yi[c] -= col[i] * v[c];
      }
      axpys<K>(col + nscol, m, v, u);
    }
    for (int i = 0; i < m; ++i) {  // rows ascending: those below col_end come first
      const int r = rows[i];
      if (r < col_end) {
        double* yr = y + static_cast<std::ptrdiff_t>(K) * r;
        for (int c = 0; c < K; ++c) yr[c] -= u[static_cast<std::ptrdiff_t>(c) * m + i];
      } else {
        double* dr = delta + static_cast<std::ptrdiff_t>(K) * top_index[r];
        for (int c = 0; c < K; ++c) dr[c] += u[static_cast<std::ptrdiff_t>(c) * m + i];
      }
    }
  }

  /// Backward: subtracts the off-diagonal rows' (final) values, then solves the diagonal block.
  void backward(int s, double* g) const {
    const int k0 = L.super[s], nscol = L.super[s + 1] - k0, nsrow = L.pi[s + 1] - L.pi[s], m = nsrow - nscol;
    const int* rows = L.s_rows + L.pi[s] + nscol;
    const double* block = x + L.px[s];
    for (int i = 0; i < m; ++i) {
      const double* yi = y + static_cast<std::ptrdiff_t>(K) * rows[i];
      for (int c = 0; c < K; ++c) g[static_cast<std::ptrdiff_t>(c) * m + i] = yi[c];
    }
    // Columns front to back, as they lie in memory (a backward walk defeats the prefetcher).
    for (int j = 0; j < nscol; ++j) {
      const double* off = block + static_cast<std::ptrdiff_t>(j) * nsrow + nscol;
      double* yj = y + static_cast<std::ptrdiff_t>(K) * (k0 + j);
      double sum[K];
      dots<K>(off, m, g, sum);
      for (int c = 0; c < K; ++c) yj[c] -= sum[c];
    }
    for (int j = nscol; j-- > 0;) {
      const double* col = block + static_cast<std::ptrdiff_t>(j) * nsrow;
      double* yj = y + static_cast<std::ptrdiff_t>(K) * (k0 + j);
      double sum[K];
      interleaved_dots<K>(col + j + 1, nscol - j - 1, yj + K, sum);
      for (int c = 0; c < K; ++c) yj[c] = (yj[c] - sum[c]) / col[j];
    }
  }
};

/// The supernodal elimination tree: a supernode's parent holds its first off-diagonal row.
struct SupernodeTree {
  std::vector<int> parent;   // -1 for a root
  std::vector<int> first;    // lowest supernode in the subtree
  std::vector<double> work;  // factor entries in the subtree
  double total = 0.0;
  Index max_offdiag = 0;     // most off-diagonal rows of a supernode
  bool postordered = true;   // every subtree is the range [first, root]
};

SupernodeTree supernode_tree(const SupernodalLayout& layout) {
  const int nsuper = static_cast<int>(layout.nsuper);
  std::vector<int> of_column(static_cast<size_t>(layout.n));
  for (int s = 0; s < nsuper; ++s)
    for (int k = layout.super[s]; k < layout.super[s + 1]; ++k) of_column[k] = s;
  SupernodeTree t;
  t.parent.assign(static_cast<size_t>(nsuper), -1);
  t.first.resize(static_cast<size_t>(nsuper));
  t.work.assign(static_cast<size_t>(nsuper), 0.0);
  std::vector<int> count(static_cast<size_t>(nsuper), 1);  // supernodes in the subtree
  for (int s = 0; s < nsuper; ++s) {
    const int nscol = layout.super[s + 1] - layout.super[s], nsrow = layout.pi[s + 1] - layout.pi[s];
    t.first[s] = s;
    t.max_offdiag = std::max<Index>(t.max_offdiag, nsrow - nscol);
    t.work[s] = static_cast<double>(nscol) * nsrow;
    t.total += t.work[s];
    if (nsrow > nscol) t.parent[s] = of_column[layout.s_rows[layout.pi[s] + nscol]];
  }
  for (int s = 0; s < nsuper && t.postordered; ++s) {
    const int p = t.parent[s];
    if (p < 0) continue;
    t.postordered = p > s;  // children first: the sums below are then complete when read
    t.work[p] += t.work[s];
    t.first[p] = std::min(t.first[p], t.first[s]);
    count[p] += count[s];
  }
  for (int s = 0; s < nsuper && t.postordered; ++s) t.postordered = count[s] == s - t.first[s] + 1;
  return t;
}

}  // namespace

SupernodalSolve::SupernodalSolve(const SupernodalLayout& layout) : layout_(layout) {
  const Index n = layout.n;
  const int nsuper = static_cast<int>(layout.nsuper);
  const SupernodeTree tree = supernode_tree(layout);
  const std::vector<int>& parent = tree.parent;
  const std::vector<int>& first = tree.first;
  const std::vector<double>& work = tree.work;
  const double total = tree.total;
  max_offdiag_ = tree.max_offdiag;
  std::vector<char> in_top(static_cast<size_t>(nsuper), 1);
  if (tree.postordered && total >= kParallelEntries) {
    // Split off the heaviest subtree's root until no subtree holds more than an eighth of a
    // task's share; then deal the subtrees, heaviest first, to the lightest task.
    std::vector<std::vector<int>> children(static_cast<size_t>(nsuper));
    std::vector<int> candidates;
    for (int s = 0; s < nsuper; ++s) {
      if (parent[s] >= 0) children[parent[s]].push_back(s);
      else candidates.push_back(s);
    }
    const double limit = total / (8.0 * kTasks);
    std::vector<int> top;
    for (;;) {
      auto heaviest = std::max_element(candidates.begin(), candidates.end(),
                                       [&](int a, int b) { return work[a] < work[b] || (work[a] == work[b] && a > b); });
      if (heaviest == candidates.end() || work[*heaviest] <= limit) break;
      const int s = *heaviest;
      candidates.erase(heaviest);
      top.push_back(s);
      candidates.insert(candidates.end(), children[s].begin(), children[s].end());
    }
    std::sort(candidates.begin(), candidates.end(), [&](int a, int b) { return work[a] > work[b] || (work[a] == work[b] && a < b); });
    bins_.assign(kTasks, {});
    std::vector<double> load(kTasks, 0.0);
    for (int s : candidates) {
      const int b = static_cast<int>(std::min_element(load.begin(), load.end()) - load.begin());
      load[b] += work[s];
      bins_[b].push_back({first[s], s});
      for (int t = first[s]; t <= s; ++t) in_top[t] = 0;
    }
    for (auto& bin : bins_) std::sort(bin.begin(), bin.end(), [](const Range& a, const Range& b) { return a.first < b.first; });
    bins_.erase(std::remove_if(bins_.begin(), bins_.end(), [](const std::vector<Range>& b) { return b.empty(); }), bins_.end());
  }
  top_index_.assign(static_cast<size_t>(n), -1);
  for (int s = 0; s < nsuper; ++s) {
    if (!in_top[s]) continue;
    top_.push_back(s);
    for (int k = layout.super[s]; k < layout.super[s + 1]; ++k) top_index_[k] = static_cast<int>(top_columns_++);
  }
}

template <int K>
void SupernodalSolve::solve_block(const double* x, double* y, double* delta, std::vector<double>& scratch) const {
  const Sweeps<K> sweeps{layout_, x, y};
  const size_t per_task = static_cast<size_t>(K) * static_cast<size_t>(std::max<Index>(max_offdiag_, 1));
  const size_t tasks = bins_.size();
  scratch.resize(per_task * std::max<size_t>(tasks, 1));
  const size_t top_size = static_cast<size_t>(K) * static_cast<size_t>(top_columns_);
  auto over_tasks = [&](auto&& fn) {
    tbb::parallel_for(size_t{0}, tasks, [&](size_t b) { fn(b, scratch.data() + b * per_task); });
  };
  // Forward: the subtrees (top rows' updates gathered per task), then the top in order.
  over_tasks([&](size_t b, double* u) {
    double* d = delta + b * top_size;
    std::fill(d, d + top_size, 0.0);
    for (const Range& r : bins_[b]) {
      const int col_end = layout_.super[r.last + 1];  // the subtree's columns end here
      for (int s = r.first; s <= r.last; ++s) sweeps.forward(s, col_end, top_index_.data(), d, u);
    }
  });
  for (size_t b = 0; b < tasks; ++b) {  // in task order: the same sums whatever ran first
    const double* d = delta + b * top_size;
    for (int s : top_)
      for (int k = layout_.super[s]; k < layout_.super[s + 1]; ++k)
        for (int c = 0; c < K; ++c) y[static_cast<size_t>(K) * k + c] -= d[static_cast<size_t>(K) * top_index_[k] + c];
  }
  const int n = static_cast<int>(layout_.n);
  for (int s : top_) sweeps.forward(s, n, nullptr, nullptr, scratch.data());
  // Backward: the top in reverse, then the subtrees, each reading only its ancestors' rows.
  for (auto it = top_.rbegin(); it != top_.rend(); ++it) sweeps.backward(*it, scratch.data());
  over_tasks([&](size_t b, double* g) {
    for (const Range& r : bins_[b])
      for (int s = r.last; s >= r.first; --s) sweeps.backward(s, g);
  });
}

Eigen::MatrixXd SupernodalSolve::solve(const double* x, const Eigen::Ref<const Eigen::MatrixXd>& B) const {
  const Index n = layout_.n, ncols = B.cols();
  Eigen::MatrixXd X(n, ncols);
  std::unique_lock<std::mutex> lock(workspace_mutex_, std::try_to_lock);
  Workspace own;
  Workspace& w = lock.owns_lock() ? workspace_ : own;  // kept between solves: fresh pages cost
  const int* perm = layout_.perm;
  for (Index c0 = 0; c0 < ncols; c0 += 4) {
    const int K = static_cast<int>(std::min<Index>(4, ncols - c0));
    w.y.resize(static_cast<size_t>(K) * n);
    w.delta.resize(static_cast<size_t>(K) * top_columns_ * bins_.size());  // only the tasks use it
    for (Index k = 0; k < n; ++k) {
      const Index row = perm != nullptr ? perm[k] : k;
      for (int c = 0; c < K; ++c) w.y[K * k + c] = B(row, c0 + c);
    }
    switch (K) {
      case 1: solve_block<1>(x, w.y.data(), w.delta.data(), w.scratch); break;
      case 2: solve_block<2>(x, w.y.data(), w.delta.data(), w.scratch); break;
      case 3: solve_block<3>(x, w.y.data(), w.delta.data(), w.scratch); break;
      default: solve_block<4>(x, w.y.data(), w.delta.data(), w.scratch); break;
    }
    for (Index k = 0; k < n; ++k) {
      const Index row = perm != nullptr ? perm[k] : k;
      for (int c = 0; c < K; ++c) X(row, c0 + c) = w.y[K * k + c];
    }
  }
  return X;
}

}  // namespace rgnf::detail
