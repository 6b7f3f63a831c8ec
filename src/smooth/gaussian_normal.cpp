// The Gaussian normal baseline's vertex update lives apart from gaussian_normal_filter.cpp so that
// using the filter alone does not pull in the reconstructor.

#include "rgnf/reconstruct/poisson_reconstructor.h"
#include "rgnf/smooth/gaussian_normal.h"

namespace rgnf {

RowMatrixX3d gaussian_normal_smooth(const TriMesh& mesh, const GaussianNormalParams& params) {
  const RowMatrixX3d N = gaussian_normal_filter(mesh, params);
  ReconstructParams rp;  // the defaults `rgnf filter` uses, but for λ
  rp.lambda = params.lambda;
  const PoissonReconstructor recon(mesh, rp);
  return recon.solve(N);
}

}  // namespace rgnf
