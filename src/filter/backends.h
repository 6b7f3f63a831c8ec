#pragma once
// Internal interface of the filter backends: each evaluates one rolling iteration of Eq. 1.

#include <memory>

#include "rgnf/filter/rolling_guidance.h"

namespace rgnf::detail {

/// Per-face input of the filter, shared by all backends. C and A are read only while a backend is
/// constructed (the caller may free them afterwards); N is read in every iteration.
struct FilterInput {
  const RowMatrixX3d& C;  // #F by 3 centroids
  const RowMatrixX3d& N;  // #F by 3 unit input normals (the filtered signal)
  const VectorXd& A;      // #F areas
  double sigma_s;         // absolute
  double sigma_r;
};

/// One backend, built once per filter call (spatial structures do not change between iterations).
class FilterBackendImpl {
 public:
  virtual ~FilterBackendImpl() = default;
  /// One iteration: out = normalize(Σ_j A_j w_ij N_j) with the range term on `guide`; a null guide
  /// means n^k = 0 (plain Gaussian). `progress(fraction)` is called from the calling thread.
  virtual void iterate(const RowMatrixX3d* guide, RowMatrixX3d& out, const std::function<void(double)>& progress) = 0;
};

std::unique_ptr<FilterBackendImpl> make_exact_backend(const FilterInput& input);
std::unique_ptr<FilterBackendImpl> make_cluster_backend(const FilterInput& input);

}  // namespace rgnf::detail
