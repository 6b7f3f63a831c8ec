#include <cmath>

#include <gtest/gtest.h>

#include "rgnf/errors.h"
#include "rgnf/eval/metrics.h"
#include "rgnf/filter/rolling_guidance.h"
#include "rgnf/mesh/geometry.h"
#include "rgnf/mesh/primitives.h"
#include "rgnf/mesh/topology.h"
#include "rgnf/smooth/gaussian_normal.h"
#include "support/test_support.h"

namespace rgnf {
namespace {

// Mean angle between filtered and true normals over the faces touching the cube's edges.
double edge_face_error(const TriMesh& cube, const RowMatrixX3d& N) {
  const MeshTopology topo = MeshTopology::build(cube.F, cube.V.rows());
  const RowMatrixX3d N0 = face_normals(cube);
  double sum = 0;
  int n = 0;
  for (const auto e : sharp_edges(cube, topo, 60.0))
    for (const auto f : topo.edge_faces(e)) {
      sum += angles_deg(N.row(f), N0.row(f))(0);
      ++n;
    }
  return sum / n;
}

TEST(GaussianNormal, BlursACubesEdgesTheRollingFilterRestoresThem) {
  // The paper's Sec. 3.1: iteration 1 (a Gaussian) smooths large structures' edges too; the later
  // rolling iterations bring them back.
  const TriMesh cube = grid_cube(12);
  const RowMatrixX3d g = gaussian_normal_filter(cube, {3.0, 0.5});
  FilterParams fp;
  fp.sigma_s = 3.0;
  fp.sigma_r = 0.3;
  const RowMatrixX3d r = rolling_guidance_filter(cube, fp).normals;
  const double eg = edge_face_error(cube, g), er = edge_face_error(cube, r);
  EXPECT_GT(eg, 20.0);
  EXPECT_LT(er, 0.25 * eg);
}

TEST(GaussianNormal, WithItsVertexUpdateRoundsACube) {
  const TriMesh cube = grid_cube(12);
  const TriMesh out{gaussian_normal_smooth(cube, {3.0, 0.5}), cube.F};
  const CompareReport r = compare_meshes(out, cube);
  EXPECT_GT(r.dihedral_error_mean_deg, 20.0) << "the blurred normals round the 90-degree edges";
  EXPECT_EQ(r.flipped_faces, 0);
  EXPECT_NEAR(r.volume_change, 0.0, 0.1);
}

TEST(GaussianNormal, EqualsOneRollingIteration) {
  const TriMesh s = icosphere(2);
  FilterParams fp;
  fp.sigma_s = 2.0;
  fp.iterations = 1;
  fp.sigma_r = 0.05;  // irrelevant when n^0 = 0
  RGNF_EXPECT_MATRIX_NEAR(gaussian_normal_filter(s, {2.0, 0.5}), rolling_guidance_filter(s, fp).normals, 1e-12);
}

TEST(GaussianNormal, ParametersAreChecked) {
  const TriMesh s = icosphere(1);
  EXPECT_THROW(gaussian_normal_filter(s, {0.0, 0.5}), InvalidInputError);
  EXPECT_THROW(gaussian_normal_filter(s, {2.0, -1.0}), InvalidInputError);
}

}  // namespace
}  // namespace rgnf
