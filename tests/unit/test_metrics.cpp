#include <algorithm>
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "rgnf/errors.h"
#include "rgnf/eval/metrics.h"
#include "rgnf/mesh/geometry.h"
#include "rgnf/mesh/primitives.h"
#include "rgnf/mesh/topology.h"
#include "rgnf/random.h"
#include "support/test_support.h"

namespace rgnf {
namespace {

// Brute-force distance from p to triangle (a, b, c) by dense barycentric sampling plus the three
// edges sampled finely: an upper bound that is within ~1e-3 of the exact value.
double sampled_distance(const Eigen::RowVector3d& p, const Eigen::RowVector3d& a, const Eigen::RowVector3d& b,
                        const Eigen::RowVector3d& c) {
  double best = std::numeric_limits<double>::infinity();
  const int n = 400;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; i + j <= n; ++j) {
      const double u = static_cast<double>(i) / n, v = static_cast<double>(j) / n;
      best = std::min(best, (a + u * (b - a) + v * (c - a) - p).norm());
    }
  return best;
}

TriMesh one_triangle(const Eigen::RowVector3d& a, const Eigen::RowVector3d& b, const Eigen::RowVector3d& c) {
  TriMesh m;
  m.V.resize(3, 3);
  m.V.row(0) = a;
  m.V.row(1) = b;
  m.V.row(2) = c;
  m.F.resize(1, 3);
  m.F << 0, 1, 2;
  return m;
}

TEST(Metrics, PointTriangleDistanceMatchesBruteForceInAllRegions) {
  Rng rng(7);
  for (int t = 0; t < 20; ++t) {
    const Eigen::RowVector3d a(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    const Eigen::RowVector3d b(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    const Eigen::RowVector3d c(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    const TriMesh tri = one_triangle(a, b, c);
    RowMatrixX3d P(10, 3);
    for (int i = 0; i < 10; ++i) P.row(i) << rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-2, 2);
    const VectorXd d = point_to_surface_distances(P, tri);
    for (int i = 0; i < 10; ++i) {
      const double ref = sampled_distance(P.row(i), a, b, c);
      EXPECT_LE(d(i), ref + 1e-12) << "exact distance must not exceed any sampled point's";
      EXPECT_NEAR(d(i), ref, 1e-2) << "triangle " << t << " point " << i;
    }
  }
}

TEST(Metrics, DegenerateTriangleDistanceIsFinite) {
  const TriMesh tri = one_triangle({0, 0, 0}, {1, 0, 0}, {2, 0, 0});  // collinear
  RowMatrixX3d P(2, 3);
  P << 1, 1, 0, 3, 0, 0;
  const VectorXd d = point_to_surface_distances(P, tri);
  EXPECT_NEAR(d(0), 1.0, 1e-12);
  EXPECT_NEAR(d(1), 1.0, 1e-12);
}

TEST(Metrics, BvhAgreesWithExhaustiveSearch) {
  // Each query against the whole mesh must equal the minimum over single-triangle queries.
  TriMesh sphere = icosphere(2);
  Rng rng(3);
  for (Index v = 0; v < sphere.V.rows(); ++v) sphere.V.row(v) *= rng.uniform(0.8, 1.2);  // irregular
  RowMatrixX3d P(40, 3);
  for (int i = 0; i < 40; ++i) P.row(i) << rng.uniform(-1.5, 1.5), rng.uniform(-1.5, 1.5), rng.uniform(-1.5, 1.5);
  VectorXi nearest;
  const VectorXd d = point_to_surface_distances(P, sphere, &nearest);
  for (int i = 0; i < 40; ++i) {
    double best = std::numeric_limits<double>::infinity();
    for (Index f = 0; f < sphere.F.rows(); ++f) {
      const TriMesh tri = one_triangle(sphere.V.row(sphere.F(f, 0)), sphere.V.row(sphere.F(f, 1)), sphere.V.row(sphere.F(f, 2)));
      best = std::min(best, point_to_surface_distances(P.row(i), tri)(0));
    }
    EXPECT_NEAR(d(i), best, 1e-12);
    ASSERT_GE(nearest(i), 0);
    const Index f = nearest(i);
    const TriMesh tri = one_triangle(sphere.V.row(sphere.F(f, 0)), sphere.V.row(sphere.F(f, 1)), sphere.V.row(sphere.F(f, 2)));
    EXPECT_NEAR(point_to_surface_distances(P.row(i), tri)(0), best, 1e-12) << "nearest_face must attain the distance";
  }
}

TEST(Metrics, VolumeOfCubeAndSphere) {
  EXPECT_NEAR(signed_volume(grid_cube(5)), 8.0, 1e-12);
  const double v = signed_volume(icosphere(5));
  EXPECT_LT(v, 4.0 * M_PI / 3.0);  // inscribed polyhedron
  EXPECT_NEAR(v, 4.0 * M_PI / 3.0, 0.01);
  TriMesh flipped = grid_cube(3);
  flipped.F.col(1).swap(flipped.F.col(2));
  EXPECT_NEAR(signed_volume(flipped), -8.0, 1e-12);
  // Translation does not change the volume of a closed mesh.
  TriMesh moved = grid_cube(3);
  moved.V.rowwise() += Eigen::RowVector3d(5, -3, 2);
  EXPECT_NEAR(signed_volume(moved), 8.0, 1e-10);
}

TEST(Metrics, AnglesAndTurningAngles) {
  RowMatrixX3d A(3, 3), B(3, 3);
  A << 1, 0, 0, 0, 1, 0, 0, 0, 0;
  B << 1, 0, 0, 0, 0, 1, 0, 0, 1;
  const VectorXd ang = angles_deg(A, B);
  EXPECT_NEAR(ang(0), 0.0, 1e-12);
  EXPECT_NEAR(ang(1), 90.0, 1e-12);
  EXPECT_EQ(ang(2), 90.0);  // zero row against a unit row
  EXPECT_THROW(angles_deg(A, B.topRows(2)), InvalidInputError);

  const int n = 4;
  const TriMesh cube = grid_cube(n);
  const MeshTopology topo = MeshTopology::build(cube.F, cube.V.rows());
  const VectorXd turn = edge_turning_angles_deg(face_normals(cube), topo);
  int right = 0, flat = 0;
  for (Index e = 0; e < turn.size(); ++e) {
    if (std::abs(turn(e) - 90.0) < 1e-9) ++right;
    if (std::abs(turn(e)) < 1e-9) ++flat;
  }
  EXPECT_EQ(right, 12 * n);
  EXPECT_EQ(right + flat, topo.num_edges());
  EXPECT_EQ(static_cast<int>(sharp_edges(cube, topo, 60.0).size()), 12 * n);
  EXPECT_EQ(static_cast<int>(sharp_edges(cube, topo, 95.0).size()), 0);
}

TEST(Metrics, IdenticalMeshesCompareToZero) {
  const TriMesh cube = grid_cube(6);
  const CompareReport r = compare_meshes(cube, cube);
  EXPECT_TRUE(r.same_connectivity);
  EXPECT_TRUE(r.closed);
  EXPECT_EQ(r.normal_error_mean_deg, 0.0);
  EXPECT_EQ(r.normal_error_max_deg, 0.0);
  EXPECT_EQ(r.hausdorff, 0.0);
  EXPECT_EQ(r.volume_change, 0.0);
  EXPECT_EQ(r.flipped_faces, 0);
  EXPECT_EQ(r.sharp_edges, 12 * 6);
  EXPECT_EQ(r.dihedral_error_mean_deg, 0.0);
}

TEST(Metrics, TranslationShowsAsDistanceNotAsNormalError) {
  const TriMesh gt = grid_cube(8);
  TriMesh moved = gt;
  const double le = mean_edge_length(gt);
  moved.V.col(0).array() += 0.5 * le;  // along x: the ±x faces are 0.5 le off, the others slide in-plane
  const CompareReport r = compare_meshes(moved, gt);
  EXPECT_NEAR(r.normal_error_max_deg, 0.0, 1e-9);
  EXPECT_NEAR(r.dist_to_gt_max, 0.5, 1e-9);
  EXPECT_NEAR(r.hausdorff, 0.5, 1e-9);
  EXPECT_GT(r.dist_to_gt_mean, 0.0);
  EXPECT_LT(r.dist_to_gt_mean, 0.5);
  EXPECT_NEAR(r.volume_change, 0.0, 1e-9);
}

TEST(Metrics, ScaleShowsAsVolumeChange) {
  const TriMesh gt = icosphere(3);
  TriMesh big = gt;
  big.V *= 1.1;
  const CompareReport r = compare_meshes(big, gt);
  EXPECT_NEAR(r.volume_change, 1.1 * 1.1 * 1.1 - 1.0, 1e-9);
  EXPECT_NEAR(r.normal_error_max_deg, 0.0, 1e-9);
  EXPECT_TRUE(std::isnan(r.dihedral_error_mean_deg));  // a sphere has no sharp edges
  EXPECT_EQ(r.sharp_edges, 0);
}

TEST(Metrics, PushedVertexFlipsFacesAndRoundedEdgesShowDihedralError) {
  const TriMesh gt = grid_cube(6);
  TriMesh dented = gt;
  // A vertex in the middle of the +z face slid sideways past its neighbours: faces fold over.
  Index centre = -1;
  for (Index v = 0; v < gt.V.rows(); ++v)
    if (std::abs(gt.V(v, 2) - 1) < 1e-12 && std::abs(gt.V(v, 0)) < 1e-12 && std::abs(gt.V(v, 1)) < 1e-12) centre = v;
  ASSERT_GE(centre, 0);
  dented.V(centre, 0) = 0.6;  // the grid spacing is 1/3
  CompareReport r = compare_meshes(dented, gt);
  EXPECT_GT(r.flipped_faces, 0);
  EXPECT_LE(r.flipped_faces, 6);
  EXPECT_EQ(r.dihedral_error_mean_deg, 0.0);  // the edges are untouched

  // Move the vertices next to the cube's edges: the turning angle at the edges changes.
  TriMesh rounded = gt;
  for (Index v = 0; v < gt.V.rows(); ++v) {
    int on = 0;
    for (int k = 0; k < 3; ++k) on += std::abs(std::abs(gt.V(v, k)) - 1) < 1e-12;
    if (on >= 2) rounded.V.row(v) *= 0.95;
  }
  r = compare_meshes(rounded, gt);
  EXPECT_GT(r.dihedral_error_mean_deg, 1.0);
  EXPECT_GE(r.dihedral_error_max_deg, r.dihedral_error_mean_deg);
}

TEST(Metrics, DifferentConnectivityUsesNearestFaces) {
  const TriMesh gt = grid_cube(4);
  const TriMesh fine = subdivide_midpoint(gt);  // the same surface, other faces
  const CompareReport r = compare_meshes(fine, gt);
  EXPECT_FALSE(r.same_connectivity);
  EXPECT_NEAR(r.normal_error_max_deg, 0.0, 1e-9);
  EXPECT_NEAR(r.hausdorff, 0.0, 1e-12);
  EXPECT_NEAR(r.volume_change, 0.0, 1e-12);
  EXPECT_TRUE(std::isnan(r.dihedral_error_mean_deg));
}

TEST(Metrics, OpenMeshIsNotClosed) {
  const TriMesh plane = grid_plane(4);
  const CompareReport r = compare_meshes(plane, plane);
  EXPECT_FALSE(r.closed);
}

TEST(Metrics, BadInputThrows) {
  TriMesh bad = grid_cube(2);
  bad.F(0, 0) = 999;
  EXPECT_THROW(compare_meshes(bad, grid_cube(2)), InvalidInputError);
  EXPECT_THROW(compare_meshes(grid_cube(2), bad), InvalidInputError);
  CompareOptions o;
  o.sharp_angle_deg = 0;
  EXPECT_THROW(compare_meshes(grid_cube(2), grid_cube(2), o), InvalidInputError);
}

TEST(Metrics, ManyPointsAreFast) {
  // 500k-face surface, 100k queries: the AABB tree keeps this well under a few seconds.
  const TriMesh big = subdivide_midpoint(subdivide_midpoint(icosphere(5)));
  ASSERT_GE(big.F.rows(), 300000);
  RowMatrixX3d P = icosphere(6).V * 1.01;
  const VectorXd d = point_to_surface_distances(P, big);
  EXPECT_NEAR(d.maxCoeff(), 0.01, 0.002);
}

}  // namespace
}  // namespace rgnf
