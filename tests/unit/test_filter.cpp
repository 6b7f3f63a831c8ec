#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "rgnf/errors.h"
#include "rgnf/filter/rolling_guidance.h"
#include "rgnf/mesh/geometry.h"
#include "rgnf/mesh/primitives.h"
#include "rgnf/random.h"
#include "support/test_support.h"

namespace rgnf {
namespace {

using test::angle_stats;
using test::AngleStats;
using test::sine_bumped_cube;
using test::sine_bumped_sphere;

// Eq. 1 by brute force over all face pairs, in double, untruncated.
RowMatrixX3d brute_force(const TriMesh& m, double sigma_s_rel, double sigma_r, int iterations) {
  const RowMatrixX3d C = face_centroids(m), N = face_normals(m);
  const VectorXd A = face_areas(m);
  const double ss = sigma_s_rel * mean_edge_length(m);
  const Index nf = m.F.rows();
  RowMatrixX3d guide = RowMatrixX3d::Zero(nf, 3), next(nf, 3);
  for (int k = 0; k < iterations; ++k) {
    for (Index i = 0; i < nf; ++i) {
      Eigen::RowVector3d s = Eigen::RowVector3d::Zero();
      for (Index j = 0; j < nf; ++j) {
        const double e = (C.row(i) - C.row(j)).squaredNorm() / (2 * ss * ss) +
                         (std::isinf(sigma_r) ? 0.0 : (guide.row(i) - guide.row(j)).squaredNorm() / (2 * sigma_r * sigma_r));
        s += A(j) * std::exp(-e) * N.row(j);
      }
      next.row(i) = s.normalized();
    }
    guide = next;
  }
  return guide;
}

FilterParams params(double ss, double sr, int it, FilterBackend b) {
  FilterParams p;
  p.sigma_s = ss;
  p.sigma_r = sr;
  p.iterations = it;
  p.backend = b;
  return p;
}

TEST(ExactBackend, MatchesBruteForceWithinTruncation) {
  for (const TriMesh& m : {sine_bumped_cube(6, 0.15, 2), sine_bumped_sphere(3, 0.08, 9)}) {
    for (double ss : {1.5, 3.0}) {
      const RowMatrixX3d ref = brute_force(m, ss, 0.3, 4);
      const RowMatrixX3d got = rolling_guidance_filter(m, params(ss, 0.3, 4, FilterBackend::kExact)).normals;
      // Truncation drops <= 1e-4 of each kernel's weight: angles of that order (in radians).
      EXPECT_LT(test::max_angle_deg(ref, got), 0.02) << "sigma_s " << ss;
      EXPECT_LT(test::mean_angle_deg(ref, got), 0.002) << "sigma_s " << ss;
    }
  }
}

TEST(ExactBackend, FirstIterationIsGaussianAndInfiniteSigmaRIsGaussian) {
  const TriMesh m = sine_bumped_cube(8, 0.15, 3);
  const RowMatrixX3d gauss = brute_force(m, 2.0, std::numeric_limits<double>::infinity(), 1);
  const RowMatrixX3d it1 = rolling_guidance_filter(m, params(2.0, 0.3, 1, FilterBackend::kExact)).normals;
  EXPECT_LT(test::max_angle_deg(gauss, it1), 0.02);
  const RowMatrixX3d inf3 = rolling_guidance_filter(
      m, params(2.0, std::numeric_limits<double>::infinity(), 3, FilterBackend::kExact)).normals;
  EXPECT_LT(test::max_angle_deg(gauss, inf3), 0.02);
}

TEST(ExactBackend, PlaneStaysPlane) {
  const TriMesh m = grid_plane(30);
  const RowMatrixX3d n = rolling_guidance_filter(m, params(4.0, 0.3, 5, FilterBackend::kExact)).normals;
  for (Index f = 0; f < n.rows(); ++f) ASSERT_NEAR(n(f, 2), 1.0, 1e-9);
}

TEST(ExactBackend, DegenerateFacesGiveNoNaN) {
  TriMesh m = sine_bumped_cube(6, 0.1, 2);
  // Collapse a few faces to zero area by moving a corner onto another.
  for (Index f : {3, 40, 77}) m.V.row(m.F(f, 1)) = m.V.row(m.F(f, 0));
  const RowMatrixX3d n = rolling_guidance_filter(m, params(2.0, 0.3, 5, FilterBackend::kExact)).normals;
  EXPECT_TRUE(n.allFinite());
}

TEST(ExactBackend, DeterministicForAnyThreadCount) {
  const TriMesh m = sine_bumped_sphere(4, 0.05, 12);
  FilterParams p = params(3.0, 0.3, 3, FilterBackend::kExact);
  p.threads = 1;
  const RowMatrixX3d a = rolling_guidance_filter(m, p).normals;
  p.threads = 2;
  const RowMatrixX3d b = rolling_guidance_filter(m, p).normals;
  p.threads = 3;
  const RowMatrixX3d c = rolling_guidance_filter(m, p).normals;
  EXPECT_TRUE((a.array() == b.array()).all());
  EXPECT_TRUE((a.array() == c.array()).all());
}

// A thin-walled box (two nested cubes, inner one reversed) whose walls are thinner than sigma_s:
// the Gaussian iteration sums nearly opposite normals (the cancellation case).
TriMesh thin_walled_box(int n, double wall) {
  TriMesh outer = grid_cube(n), inner = grid_cube(n);
  inner.V *= 1.0 - wall;
  for (Index f = 0; f < inner.F.rows(); ++f) std::swap(inner.F(f, 1), inner.F(f, 2));
  TriMesh m;
  m.V.resize(outer.V.rows() + inner.V.rows(), 3);
  m.V << outer.V, inner.V;
  m.F.resize(outer.F.rows() + inner.F.rows(), 3);
  m.F << outer.F, inner.F.array() + static_cast<std::int32_t>(outer.V.rows());
  return m;
}

class BackendTest : public ::testing::TestWithParam<FilterBackend> {};

TEST_P(BackendTest, PlaneStaysPlane) {
  const TriMesh m = grid_plane(40);
  const RowMatrixX3d n = rolling_guidance_filter(m, params(4.0, 0.3, 5, GetParam())).normals;
  for (Index f = 0; f < n.rows(); ++f) ASSERT_NEAR(n(f, 2), 1.0, 1e-6);
}

TEST_P(BackendTest, DegenerateFacesGiveNoNaN) {
  TriMesh m = sine_bumped_cube(10, 0.1, 3);
  for (Index f : {3, 40, 77, 500}) m.V.row(m.F(f, 1)) = m.V.row(m.F(f, 0));
  const RowMatrixX3d n = rolling_guidance_filter(m, params(3.0, 0.3, 5, GetParam())).normals;
  EXPECT_TRUE(n.allFinite());
}

TEST_P(BackendTest, DeterministicForAnyThreadCount) {
  const TriMesh m = sine_bumped_sphere(4, 0.05, 12);
  FilterParams p = params(4.0, 0.3, 3, GetParam());
  p.threads = 1;
  const RowMatrixX3d a = rolling_guidance_filter(m, p).normals;
  p.threads = 2;
  const RowMatrixX3d b = rolling_guidance_filter(m, p).normals;
  p.threads = 5;
  const RowMatrixX3d c = rolling_guidance_filter(m, p).normals;
  EXPECT_TRUE((a.array() == b.array()).all());
  EXPECT_TRUE((a.array() == c.array()).all());
}

TEST_P(BackendTest, RigidMotionAndUniformScaleChangeNothing) {
  const TriMesh m = sine_bumped_cube(12, 0.12, 3);
  TriMesh moved = m;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  for (Index v = 0; v < m.V.rows(); ++v)
    moved.V.row(v) = (3.7 * (R * m.V.row(v).transpose()) + Eigen::Vector3d(100.0, -20.0, 5.0)).transpose();
  const FilterParams p = params(4.0, 0.3, 5, GetParam());
  const RowMatrixX3d a = rolling_guidance_filter(m, p).normals;
  RowMatrixX3d b = rolling_guidance_filter(moved, p).normals;
  for (Index f = 0; f < b.rows(); ++f) b.row(f) = (R.transpose() * b.row(f).transpose()).transpose();
  const AngleStats st = angle_stats(a, b);
  // The exact backend differs only by rounding; the cluster backend's clusters move with the grid.
  const bool exact = GetParam() == FilterBackend::kExact;
  EXPECT_LT(st.mean, exact ? 1e-3 : 0.05);
  EXPECT_LT(st.max, exact ? 0.05 : 2.0);
}

TEST_P(BackendTest, InfiniteSigmaRIsGaussian) {
  const TriMesh m = sine_bumped_cube(8, 0.15, 3);
  const RowMatrixX3d gauss = brute_force(m, 2.0, std::numeric_limits<double>::infinity(), 1);
  const RowMatrixX3d inf3 =
      rolling_guidance_filter(m, params(2.0, std::numeric_limits<double>::infinity(), 3, GetParam())).normals;
  EXPECT_LT(test::max_angle_deg(gauss, inf3), GetParam() == FilterBackend::kExact ? 0.02 : 0.5);
  EXPECT_LT(test::mean_angle_deg(gauss, inf3), GetParam() == FilterBackend::kExact ? 0.002 : 0.05);
}

INSTANTIATE_TEST_SUITE_P(Backends, BackendTest,
                         ::testing::Values(FilterBackend::kExact, FilterBackend::kCluster),
                         [](const auto& info) { return std::string(to_string(info.param)); });

// The fast backend against the exact one on cases with texture, sharp edges and thin walls, at the
// issue's accuracy contract (mean <= 0.25, p99 <= 2, max <= 15 degrees) with the goal as the bar.
TEST(ClusterBackend, MatchesExact) {
  struct Case {
    const char* name;
    TriMesh mesh;
    double sigma_s;
  };
  const Case cases[] = {{"bumpy cube", sine_bumped_cube(40, 0.08, 8), 5.0},
                        {"bumpy sphere", sine_bumped_sphere(5, 0.04, 25), 5.0},
                        {"bumpy cube, large sigma", sine_bumped_cube(40, 0.08, 8), 12.0},
                        {"thin-walled box", thin_walled_box(30, 0.05), 5.0}};
  for (const Case& c : cases) {
    const RowMatrixX3d ex = rolling_guidance_filter(c.mesh, params(c.sigma_s, 0.3, 5, FilterBackend::kExact)).normals;
    const RowMatrixX3d cl = rolling_guidance_filter(c.mesh, params(c.sigma_s, 0.3, 5, FilterBackend::kCluster)).normals;
    const AngleStats st = angle_stats(ex, cl);
    std::printf("  %-26s faces %6ld  mean %.4f  p99 %.4f  max %.3f deg\n", c.name, static_cast<long>(c.mesh.F.rows()),
                st.mean, st.p99, st.max);
    EXPECT_LT(st.mean, 0.1) << c.name;
    EXPECT_LT(st.p99, 1.0) << c.name;
    EXPECT_LT(st.max, 15.0) << c.name;
  }
}

TEST(FilterParams, RejectsAbsurdValues) {
  const TriMesh m = grid_cube(2);
  for (FilterParams p : {params(-1, 0.3, 5, FilterBackend::kExact), params(std::nan(""), 0.3, 5, FilterBackend::kExact),
                         params(5, 0.0, 5, FilterBackend::kExact), params(5, -1, 5, FilterBackend::kExact),
                         params(5, 0.3, 0, FilterBackend::kExact), params(5, 0.3, 100000, FilterBackend::kExact)}) {
    EXPECT_THROW(rolling_guidance_filter(m, p), InvalidInputError);
  }
  EXPECT_THROW(parse_filter_backend("fast"), InvalidInputError);
}

TEST(FilterProgress, CancelThrows) {
  const TriMesh m = grid_cube(4);
  int calls = 0;
  EXPECT_THROW(rolling_guidance_filter(m, params(2, 0.3, 5, FilterBackend::kExact),
                                       [&](double, std::string_view) { return ++calls < 3; }),
               CancelledError);
}

}  // namespace
}  // namespace rgnf
