#include <cmath>

#include <gtest/gtest.h>

#include "rgnf/errors.h"
#include "rgnf/eval/metrics.h"
#include "rgnf/eval/synth.h"
#include "rgnf/mesh/geometry.h"
#include "rgnf/mesh/primitives.h"
#include "rgnf/random.h"
#include "rgnf/smooth/bilateral_mesh.h"
#include "rgnf/smooth/bilateral_normal.h"
#include "rgnf/smooth/laplacian.h"
#include "support/test_support.h"

namespace rgnf {
namespace {

double normal_error_vs_sphere(const TriMesh& m) {
  RowMatrixX3d ref = face_centroids(m);
  ref.rowwise().normalize();
  return angles_deg(face_normals(m), ref).mean();
}

// A 32 by 32 grid over [-1, 1]² whose right half is raised by `step` (a sharp step across one
// column of faces).
TriMesh step_plane(double step) {
  TriMesh p = grid_plane(32);
  for (Index v = 0; v < p.V.rows(); ++v)
    if (p.V(v, 0) > 1e-9) p.V(v, 2) = step;
  return p;
}

// Mean |z - z_true| over the interior vertices.
double height_error(const RowMatrixX3d& V, const TriMesh& truth) { return (V.col(2) - truth.V.col(2)).cwiseAbs().mean(); }

TEST(BilateralMesh, ReducesNoiseOnASphere) {
  TriMesh s = icosphere(4);
  s.V = add_normal_noise(s, 0.3 * mean_edge_length(s), 9);
  const double before = normal_error_vs_sphere(s);
  const double after = normal_error_vs_sphere({bilateral_mesh_denoise(s, {1.0, 0.0, 5}), s.F});
  EXPECT_LT(after, 0.6 * before);
}

TEST(BilateralMesh, KeepsAStepThatLaplacianSmoothsAway) {
  // Fleishman et al.'s point: the range weight on the height keeps features much higher than the
  // noise, where a Laplacian of the same reach rounds them off.
  const TriMesh clean = step_plane(0.25);  // 4 grid cells high
  TriMesh noisy = clean;
  Rng rng(2);
  const double le = mean_edge_length(clean);
  for (Index v = 0; v < noisy.V.rows(); ++v) noisy.V(v, 2) += 0.1 * le * rng.normal();
  const RowMatrixX3d bil = bilateral_mesh_denoise(noisy, {1.0, 0.15, 5});
  const RowMatrixX3d lap = laplacian_smooth(noisy, {0.5, 5});
  const double e_noisy = height_error(noisy.V, clean), e_bil = height_error(bil, clean), e_lap = height_error(lap, clean);
  EXPECT_LT(e_bil, e_noisy) << "noise must go down";
  EXPECT_LT(e_bil, 0.5 * e_lap) << "the step must survive better than under Laplacian smoothing";
  // The step's height stays: compare the mean heights a few cells either side of it.
  double left = 0, right = 0;
  int nl = 0, nr = 0;
  for (Index v = 0; v < clean.V.rows(); ++v) {
    const double x = clean.V(v, 0);
    if (x > -0.3 && x < -0.1) { left += bil(v, 2); ++nl; }
    if (x > 0.1 && x < 0.3) { right += bil(v, 2); ++nr; }
  }
  EXPECT_NEAR(right / nr - left / nl, 0.25, 0.02);
}

TEST(BilateralMesh, ParametersAreChecked) {
  const TriMesh s = icosphere(1);
  EXPECT_THROW(bilateral_mesh_denoise(s, {0.0, 0.0, 1}), InvalidInputError);
  EXPECT_THROW(bilateral_mesh_denoise(s, {1.0, -1.0, 1}), InvalidInputError);
  EXPECT_THROW(bilateral_mesh_denoise(s, {1.0, 0.0, -2}), InvalidInputError);
  RGNF_EXPECT_MATRIX_NEAR(bilateral_mesh_denoise(s, {1.0, 0.0, 0}), s.V, 0.0);
}

TEST(BilateralNormal, KeepsANoisyCubesEdges) {
  // Zheng et al.'s claim: the range weight on normals stops smoothing across sharp edges.
  const TriMesh cube = grid_cube(16);
  TriMesh noisy = cube;
  noisy.V = add_normal_noise(cube, 0.2 * mean_edge_length(cube), 4);
  const CompareReport before = compare_meshes(noisy, cube);
  const TriMesh bnf{bilateral_normal_smooth(noisy, {1.0, 0.35, 20, 20}), cube.F};
  const TriMesh lap{laplacian_smooth(noisy, {0.5, 10}), cube.F};
  const CompareReport rb = compare_meshes(bnf, cube), rl = compare_meshes(lap, cube);
  EXPECT_LT(rb.normal_error_mean_deg, 0.5 * before.normal_error_mean_deg);
  EXPECT_LT(rb.dihedral_error_mean_deg, 8.0) << "edges must stay close to 90 degrees";
  EXPECT_GT(rl.dihedral_error_mean_deg, 3.0 * rb.dihedral_error_mean_deg) << "Laplacian rounds them";
  EXPECT_EQ(rb.flipped_faces, 0);
}

TEST(BilateralNormal, FilteredNormalsAreUnitAndFlatStaysFlat) {
  const TriMesh plane = grid_plane(6);
  RGNF_EXPECT_MATRIX_NEAR(bilateral_normal_filter(plane, {}), face_normals(plane), 1e-12);
  RGNF_EXPECT_MATRIX_NEAR(bilateral_normal_smooth(plane, {}), plane.V, 1e-12);
  // Across a cube's edges the range weight is tiny but not zero: the normals bend a little only.
  const TriMesh cube = grid_cube(6);
  EXPECT_LT(test::max_angle_deg(bilateral_normal_filter(cube, {}), face_normals(cube)), 0.2);
  TriMesh noisy = cube;
  noisy.V = add_normal_noise(cube, 0.1 * mean_edge_length(cube), 1);
  const RowMatrixX3d M = bilateral_normal_filter(noisy, {});
  for (Index f = 0; f < M.rows(); ++f) EXPECT_NEAR(M.row(f).norm(), 1.0, 1e-12);
}

TEST(BilateralNormal, VertexUpdateFollowsTheTargetNormals) {
  // Target normals of a tilted plane: the iterative update rotates a flat grid towards them.
  const TriMesh plane = grid_plane(8);
  RowMatrixX3d target(plane.F.rows(), 3);
  target.rowwise() = Eigen::RowVector3d(0, 0, 1);
  RGNF_EXPECT_MATRIX_NEAR(normal_guided_vertex_update(plane, target, 10), plane.V, 1e-15);
  EXPECT_THROW(normal_guided_vertex_update(plane, target.topRows(3), 10), InvalidInputError);
  TriMesh bumpy = plane;
  for (Index v = 0; v < bumpy.V.rows(); ++v) bumpy.V(v, 2) = 0.05 * std::sin(9.0 * bumpy.V(v, 0));
  const TriMesh updated{normal_guided_vertex_update(bumpy, target, 50), bumpy.F};
  EXPECT_LT(angles_deg(face_normals(updated), target).mean(), 0.5 * angles_deg(face_normals(bumpy), target).mean());
}

TEST(BilateralNormal, ParametersAreChecked) {
  const TriMesh s = icosphere(1);
  EXPECT_THROW(bilateral_normal_filter(s, {0.0, 0.35, 1, 1}), InvalidInputError);
  EXPECT_THROW(bilateral_normal_filter(s, {1.0, 0.0, 1, 1}), InvalidInputError);
  EXPECT_THROW(bilateral_normal_smooth(s, {1.0, 0.35, 1, -1}), InvalidInputError);
}

}  // namespace
}  // namespace rgnf
