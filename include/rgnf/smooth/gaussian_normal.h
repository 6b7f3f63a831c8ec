#pragma once
/// \file gaussian_normal.h
/// Baseline: the Gaussian normal filter, i.e. one pass of Eq. 1 with n^0 = 0 (the first rolling
/// iteration: a plain area-weighted Gaussian of the face normals over centroid distance), followed
/// by the same Poisson vertex update rgnf uses (Eq. 2, λ = 0.5). Compared with rgnf it isolates
/// what the rolling (iterations 2..N) adds.

#include "rgnf/types.h"

namespace rgnf {

struct GaussianNormalParams {
  double sigma_s = 5.0;  ///< spatial σ in mean edge lengths of the input (--sigma-s)
  double lambda = 0.5;   ///< E_smooth weight of the Poisson update (--lambda)
  /// \throw InvalidInputError
  void validate() const;
};

/// #F by 3 Gaussian-filtered unit normals. \throw InvalidInputError
RowMatrixX3d gaussian_normal_filter(const TriMesh& mesh, const GaussianNormalParams& params = {});

/// #V by 3 positions: the normals above, then PoissonReconstructor. \throw InvalidInputError, SolverError
RowMatrixX3d gaussian_normal_smooth(const TriMesh& mesh, const GaussianNormalParams& params = {});

}  // namespace rgnf
