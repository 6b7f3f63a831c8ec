#include <cmath>

#include <gtest/gtest.h>

#include "rgnf/errors.h"
#include "rgnf/eval/metrics.h"
#include "rgnf/eval/synth.h"
#include "rgnf/mesh/geometry.h"
#include "rgnf/mesh/primitives.h"
#include "rgnf/random.h"
#include "rgnf/smooth/l0.h"
#include "support/test_support.h"

namespace rgnf {
namespace {

// The closest of the six cube face normals to each row, and the angle to it.
VectorXd angle_to_nearest_axis(const RowMatrixX3d& N) {
  VectorXd out(N.rows());
  for (Index f = 0; f < N.rows(); ++f) {
    const double c = N.row(f).cwiseAbs().maxCoeff() / std::max(N.row(f).norm(), 1e-300);
    out(f) = std::acos(std::clamp(c, -1.0, 1.0)) * 180.0 / M_PI;
  }
  return out;
}

TEST(L0, MakesANoisyCubePiecewiseFlat) {
  // He and Schaefer's claim: minimising the number of non-zero edge operators recovers piecewise
  // planar shapes with their sharp edges.
  const TriMesh cube = grid_cube(12);
  TriMesh noisy = cube;
  noisy.V = add_normal_noise(cube, 0.2 * mean_edge_length(cube), 8);
  L0Params p;
  p.lambda_rel = 0.1;
  const TriMesh out{l0_smooth(noisy, p), cube.F};
  const VectorXd before = angle_to_nearest_axis(face_normals(noisy)), after = angle_to_nearest_axis(face_normals(out));
  EXPECT_GT(before.mean(), 8.0);
  EXPECT_LT(after.mean(), 0.15 * before.mean());
  int flat = 0;
  for (Index f = 0; f < after.size(); ++f) flat += after(f) < 2.0;
  EXPECT_GT(flat, 0.9 * after.size()) << "almost every face must lie in one of the cube's planes";
  const CompareReport r0 = compare_meshes(noisy, cube), r = compare_meshes(out, cube);
  EXPECT_LT(r.dihedral_error_mean_deg, 0.6 * r0.dihedral_error_mean_deg);
  EXPECT_EQ(r.flipped_faces, 0);
}

TEST(L0, LargerLambdaSmoothsMore) {
  TriMesh s = icosphere(3);
  s.V = add_normal_noise(s, 0.2 * mean_edge_length(s), 2);
  L0Params small, large;
  small.lambda_rel = 0.002;
  large.lambda_rel = 0.2;
  const TriMesh a{l0_smooth(s, small), s.F}, b{l0_smooth(s, large), s.F};
  const MeshTopology topo = MeshTopology::build(s.F, s.V.rows());
  // Fewer edges with a visible kink after the stronger setting.
  auto kinked = [&](const TriMesh& m) {
    const VectorXd t = edge_turning_angles_deg(face_normals(m), topo);
    return (t.array() > 3.0).count();
  };
  EXPECT_LT(kinked(b), kinked(a));
}

TEST(L0, PlanarMeshIsAFixedPoint) {
  // The edge operator vanishes on coplanar triangle pairs, and the data term keeps the positions.
  TriMesh plane = grid_plane(6);
  Rng rng(1);
  for (Index v = 0; v < plane.V.rows(); ++v) {  // irregular but planar
    plane.V(v, 0) += 0.02 * rng.uniform(-1, 1);
    plane.V(v, 1) += 0.02 * rng.uniform(-1, 1);
  }
  L0Params p;
  p.alpha_rel = 0.0;  // the regulariser would move vertices within the plane
  const RowMatrixX3d out = l0_smooth(plane, p);
  RGNF_EXPECT_MATRIX_NEAR(out, plane.V, 1e-9);
}

TEST(L0, ParametersAreChecked) {
  const TriMesh s = icosphere(1);
  L0Params p;
  p.kappa = 1.0;
  EXPECT_THROW(l0_smooth(s, p), InvalidInputError);
  p = {};
  p.beta_max = p.beta0 / 2;
  EXPECT_THROW(l0_smooth(s, p), InvalidInputError);
  p = {};
  p.lambda_rel = -1;
  EXPECT_THROW(l0_smooth(s, p), InvalidInputError);
  p = {};
  int calls = 0;
  EXPECT_THROW(l0_smooth(s, p, [&](double, std::string_view) { return ++calls < 3; }), CancelledError);
  EXPECT_EQ(calls, 3);
}

}  // namespace
}  // namespace rgnf
