// Multi-scale decomposition: exact recombination, layers against independent reconstructions,
// what a gain does, parameter checks.

#include <cmath>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "rgnf/edit/decompose.h"
#include "rgnf/errors.h"
#include "rgnf/filter/rolling_guidance.h"
#include "rgnf/mesh/geometry.h"
#include "rgnf/mesh/primitives.h"
#include "support/test_support.h"
#include "test_edit_cases.h"

namespace rgnf {
namespace {

/// Acceptance: decompose then recompose with unit gains reproduces the input within this share of
/// the bounding-box diagonal.
constexpr double kRecomposeTol = 1e-9;

DecomposeParams params(std::vector<double> sigmas) {
  DecomposeParams p;
  p.sigma_s = std::move(sigmas);
  p.filter.backend = FilterBackend::kExact;
  return p;
}

/// A sphere with two scales of texture: broad bumps and fine ripples.
TriMesh two_scale_sphere() {
  TriMesh m = icosphere(4);
  const double le = mean_edge_length(m);
  for (Index v = 0; v < m.V.rows(); ++v) {
    const Eigen::RowVector3d u = m.V.row(v).normalized();
    const double coarse = 2.0 * le * test::sphere_bump(u, 5.0, false);
    const double fine = 0.4 * le * test::sphere_bump(u, 30.0, false);
    m.V.row(v) = u * (1.0 + coarse + fine);
  }
  return m;
}

TEST(Decompose, UnitGainsReproduceTheInput) {
  for (const TriMesh& m : {two_scale_sphere(), test::bumpy_cube(10, 2, 1.0).textured}) {
    const Decomposition d = decompose(m, params({1.5, 3.0, 6.0}));
    ASSERT_EQ(d.bases.size(), 3u);
    ASSERT_EQ(d.details.size(), 3u);
    EXPECT_EQ(d.F, m.F);
    const RowMatrixX3d X = recompose(d, {1.0, 1.0, 1.0});
    const double err = (X - m.V).cwiseAbs().maxCoeff() / bounding_box(m.V).diagonal();
    std::printf("[figure] decompose/recompose, unit gains: max deviation %.3g of the diagonal\n", err);
    EXPECT_LE(err, kRecomposeTol);
    // The coarsest base plus all layers, and each intermediate base plus the finer layers.
    for (size_t k = 0; k < d.bases.size(); ++k) {
      RowMatrixX3d Y = d.bases[k];
      for (size_t j = k + 1; j-- > 0;) Y += d.details[j];
      EXPECT_LE((Y - m.V).cwiseAbs().maxCoeff() / bounding_box(m.V).diagonal(), kRecomposeTol) << "base " << k;
    }
  }
}

TEST(Decompose, BasesAreTheFilterAtEachScale) {
  // Each base is the filter at its scale followed by Eq. 2 on the input (one shared factorisation):
  // the same as a separate reconstruction.
  const TriMesh m = two_scale_sphere();
  const DecomposeParams p = params({2.0, 5.0});
  const Decomposition d = decompose(m, p);
  const double le = mean_edge_length(m);
  EXPECT_DOUBLE_EQ(d.mean_edge_length, le);
  const PoissonReconstructor rec(m, p.reconstruct);
  for (size_t k = 0; k < 2; ++k) {
    EXPECT_DOUBLE_EQ(d.sigma_s_abs[k], p.sigma_s[k] * le);
    FilterParams f = p.filter;
    f.sigma_s = p.sigma_s[k];
    const RowMatrixX3d N = rolling_guidance_filter(m, f).normals;
    RGNF_EXPECT_MATRIX_NEAR(d.bases[k], rec.solve_gradients(rec.target_gradients(N)), 1e-13);
  }
}

TEST(Decompose, LayersSeparateScalesAndGainsScaleThem) {
  // The fine ripples (about 2 edge lengths across) go to the finest layer; the broad bumps stay
  // in the bases until the coarse scale. A zero gain on the finest layer removes the ripples
  // and nothing else; a gain of 2 doubles the layer's displacement exactly.
  const TriMesh m = two_scale_sphere();
  const Decomposition d = decompose(m, params({2.0, 8.0}));
  const auto rms = [](const RowMatrixX3d& D) { return std::sqrt(D.rowwise().squaredNorm().mean()); };
  const double le = d.mean_edge_length;
  std::printf("[figure] layer RMS (edge lengths): fine %.3f, coarse %.3f\n", rms(d.details[0]) / le,
              rms(d.details[1]) / le);
  EXPECT_GT(rms(d.details[0]), 0.1 * le);
  EXPECT_GT(rms(d.details[1]), rms(d.details[0]));  // the broad bumps are larger
  const RowMatrixX3d no_fine = recompose(d, {0.0, 1.0});
  EXPECT_LE((no_fine - d.bases[0]).cwiseAbs().maxCoeff(), 1e-12);
  const RowMatrixX3d boosted = recompose(d, {2.0, 1.0});
  EXPECT_LE((boosted - (m.V + d.details[0])).cwiseAbs().maxCoeff(), 1e-12);
  // Mostly along the normal: the layer's normal component carries most of its energy.
  const RowMatrixX3d n = d.bases[0].rowwise().normalized();  // a sphere's normal is its position
  const double normal_part = (d.details[0].cwiseProduct(n)).rowwise().sum().squaredNorm();
  EXPECT_GT(normal_part, 0.8 * d.details[0].squaredNorm());
}

TEST(Decompose, RejectsBadInput) {
  const TriMesh m = icosphere(2);
  EXPECT_THROW(decompose(m, params({})), InvalidInputError);
  EXPECT_THROW(decompose(m, params({4.0, 2.0})), InvalidInputError);
  EXPECT_THROW(decompose(m, params({2.0, 2.0})), InvalidInputError);
  EXPECT_THROW(decompose(m, params({-1.0})), InvalidInputError);
  DecomposeParams sun = params({2.0});
  sun.reconstruct.update = UpdateMethod::kSun;
  EXPECT_THROW(decompose(m, sun), InvalidInputError);
  const Decomposition d = decompose(m, params({2.0}));
  EXPECT_THROW(recompose(d, {}), InvalidInputError);
  EXPECT_THROW(recompose(d, {std::nan("")}), InvalidInputError);
  EXPECT_THROW(recompose(d.bases[0], {RowMatrixX3d::Zero(3, 3)}, {1.0}), InvalidInputError);
  EXPECT_THROW(decomposition_from_bases(m, {RowMatrixX3d::Zero(2, 3)}, {1.0}), InvalidInputError);
}

}  // namespace
}  // namespace rgnf
