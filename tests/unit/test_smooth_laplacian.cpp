#include <cmath>

#include <gtest/gtest.h>

#include "rgnf/errors.h"
#include "rgnf/eval/metrics.h"
#include "rgnf/eval/synth.h"
#include "rgnf/mesh/geometry.h"
#include "rgnf/mesh/primitives.h"
#include "rgnf/smooth/laplacian.h"
#include "support/test_support.h"

namespace rgnf {
namespace {

TriMesh noisy_sphere(double noise_rel, std::uint64_t seed = 5) {
  TriMesh s = icosphere(4);
  s.V = add_normal_noise(s, noise_rel * mean_edge_length(s), seed);
  return s;
}

double normal_error_vs_sphere(const TriMesh& m) {
  // The exact sphere's normal at each face is its centroid's direction.
  RowMatrixX3d ref = face_centroids(m);
  ref.rowwise().normalize();
  return angles_deg(face_normals(m), ref).mean();
}

TEST(Laplacian, ShrinksASphereTaubinDoesNot) {
  // Taubin 1995's claim: the λ|μ pair is a low-pass filter without shrinkage; plain umbrella
  // smoothing shrinks towards the centroid.
  const TriMesh sphere = icosphere(4);
  const double v0 = signed_volume(sphere);
  const TriMesh lap{laplacian_smooth(sphere, {0.5, 50}), sphere.F};
  const TriMesh tau{taubin_smooth(sphere, {0.5, 0.1, 50}), sphere.F};
  const double lap_change = signed_volume(lap) / v0 - 1.0, tau_change = signed_volume(tau) / v0 - 1.0;
  EXPECT_LT(lap_change, -0.05) << "uniform Laplacian must shrink the sphere noticeably";
  EXPECT_LT(std::abs(tau_change), 0.02) << "Taubin must keep the volume within 2%";
  EXPECT_LT(std::abs(tau_change), 0.2 * std::abs(lap_change));
}

TEST(Laplacian, BothRemoveNoise) {
  const TriMesh noisy = noisy_sphere(0.3);
  const double before = normal_error_vs_sphere(noisy);
  const double lap = normal_error_vs_sphere({laplacian_smooth(noisy, {0.5, 10}), noisy.F});
  const double tau = normal_error_vs_sphere({taubin_smooth(noisy, {0.5, 0.05, 10}), noisy.F});
  EXPECT_LT(lap, 0.5 * before);
  EXPECT_LT(tau, 0.6 * before);
}

TEST(Laplacian, ZeroIterationsIsIdentityAndBoundaryStays) {
  const TriMesh plane = [] {
    TriMesh p = grid_plane(10);
    for (Index v = 0; v < p.V.rows(); ++v) p.V(v, 2) = 0.1 * std::sin(7.0 * p.V(v, 0)) * std::cos(5.0 * p.V(v, 1));
    return p;
  }();
  RGNF_EXPECT_MATRIX_NEAR(laplacian_smooth(plane, {0.5, 0}), plane.V, 0.0);
  const RowMatrixX3d lap = laplacian_smooth(plane, {0.5, 20});
  const RowMatrixX3d tau = taubin_smooth(plane, {0.5, 0.1, 20});
  int boundary = 0;
  for (Index v = 0; v < plane.V.rows(); ++v) {
    if (std::abs(std::abs(plane.V(v, 0)) - 1) < 1e-12 || std::abs(std::abs(plane.V(v, 1)) - 1) < 1e-12) {
      ++boundary;
      EXPECT_EQ((lap.row(v) - plane.V.row(v)).norm(), 0.0);
      EXPECT_EQ((tau.row(v) - plane.V.row(v)).norm(), 0.0);
    }
  }
  EXPECT_EQ(boundary, 40);
  EXPECT_GT((lap - plane.V).norm(), 0.0);
}

TEST(Laplacian, TaubinMuFollowsThePassBand) {
  TaubinParams p;
  p.lambda = 0.6307;
  p.kpb = 0.1;
  EXPECT_NEAR(p.mu(), -0.6732, 1e-4);  // Taubin's own example pair
  EXPECT_NEAR(1.0 / p.lambda + 1.0 / p.mu(), p.kpb, 1e-12);
}

TEST(Laplacian, BadParametersThrow) {
  const TriMesh s = icosphere(1);
  EXPECT_THROW(laplacian_smooth(s, {0.0, 3}), InvalidInputError);
  EXPECT_THROW(laplacian_smooth(s, {1.5, 3}), InvalidInputError);
  EXPECT_THROW(laplacian_smooth(s, {0.5, -1}), InvalidInputError);
  EXPECT_THROW(taubin_smooth(s, {0.5, 0.0, 3}), InvalidInputError);
  EXPECT_THROW(taubin_smooth(s, {0.5, 1.5, 3}), InvalidInputError);
  TriMesh bad = s;
  bad.V(0, 0) = NAN;
  EXPECT_THROW(laplacian_smooth(bad, {}), InvalidInputError);
}

}  // namespace
}  // namespace rgnf
