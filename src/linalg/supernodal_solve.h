#pragma once
// Forward and backward substitution with a supernodal Cholesky factor in CHOLMOD's layout, the
// right-hand sides interleaved by row and independent subtrees of the elimination tree solved
// concurrently (see supernodal_solve.cpp for why this beats cholmod_solve here).

#include <mutex>
#include <vector>

#include <Eigen/Core>

#include "rgnf/types.h"

namespace rgnf::detail {

/// The symbolic part of a supernodal LLᵀ = P A Pᵀ factor as CHOLMOD stores it (int indices).
/// Supernode s holds columns [super[s], super[s+1]); its row indices are s_rows[pi[s] .. pi[s+1])
/// (its own columns first, in order) and its values a dense column-major block at x + px[s] with
/// pi[s+1] - pi[s] rows. perm[k] is the row of A eliminated k-th.
struct SupernodalLayout {
  Index n = 0;
  Index nsuper = 0;
  const int* super = nullptr;
  const int* pi = nullptr;
  const int* px = nullptr;
  const int* s_rows = nullptr;
  const int* perm = nullptr;  // null: the identity
};

/// A plan for solving with one factor structure: which subtrees go to which task. A function of
/// the structure alone, so results do not depend on the number of threads that run it.
class SupernodalSolve {
 public:
  explicit SupernodalSolve(const SupernodalLayout& layout);

  /// X = A⁻¹ B with the factor values x (laid out as the structure says). Thread-safe.
  Eigen::MatrixXd solve(const double* x, const Eigen::Ref<const Eigen::MatrixXd>& B) const;

  /// How many tasks the subtrees were split into (0: the whole tree is solved in order).
  int tasks() const { return static_cast<int>(bins_.size()); }

 private:
  struct Range {
    int first, last;  // supernodes [first, last]: a whole subtree, last its root
  };
  struct Workspace {
    std::vector<double> y, delta, scratch;
  };
  template <int K>
  void solve_block(const double* x, double* y, double* delta, std::vector<double>& scratch) const;

  SupernodalLayout layout_;
  std::vector<std::vector<Range>> bins_;  // one task each
  std::vector<int> top_;                  // supernodes above the subtrees, ascending
  std::vector<int> top_index_;            // per column: its place among the top columns, or -1
  Index top_columns_ = 0;
  Index max_offdiag_ = 0;                 // most off-diagonal rows of a supernode
  mutable std::mutex workspace_mutex_;
  mutable Workspace workspace_;           // reused by solves that find it free
};

}  // namespace rgnf::detail
