// Texture editing (E_Edit, Sec. 4.2): identities, the filter path at t = 0, linearity in t, and
// the bump height against a known procedural base.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "rgnf/edit/texture_edit.h"
#include "rgnf/errors.h"
#include "rgnf/filter/rolling_guidance.h"
#include "rgnf/mesh/geometry.h"
#include "rgnf/mesh/primitives.h"
#include "rgnf/reconstruct/vertex_update.h"
#include "support/test_support.h"
#include "test_edit_cases.h"

namespace rgnf {
namespace {

/// Acceptance: t = 1 with λ = 0 returns the input within this share of the bounding-box diagonal.
constexpr double kReturnTol = 1e-6;
/// t = 0 against `rgnf filter`'s path (solve(normals) vs solve_gradients(target_gradients(normals))):
/// the same arithmetic up to one rounding per face of J·P·∇φ vs J·∇φ.
constexpr double kSamePathTol = 1e-12;
/// Acceptance: bump height scales with t within 10% (t = 0.5, 2).
constexpr double kHeightScaleTol = 0.10;

double max_dev_rel(const RowMatrixX3d& X, const RowMatrixX3d& Y) {
  return (X - Y).cwiseAbs().maxCoeff() / bounding_box(Y).diagonal();
}

FilterParams filter_params(double sigma_s) {
  FilterParams p;
  p.sigma_s = sigma_s;
  p.backend = FilterBackend::kExact;
  return p;
}

TEST(TextureEdit, TOneWithLambdaZeroReturnsTheInput) {
  for (const auto& c : {test::bumpy_sphere(4, 10.0, 1.0), test::bumpy_cube(12, 3, 1.5)}) {
    TextureEditParams p;
    p.t = {1.0};
    p.filter = filter_params(3.0);
    p.reconstruct.lambda = 0.0;
    const TextureEditResult r = texture_edit(c.textured, p);
    ASSERT_EQ(r.positions.size(), 1u);
    const double dev = max_dev_rel(r.positions[0], c.textured.V);
    std::printf("[figure] %s: t = 1, lambda = 0: max deviation %.3g of the diagonal\n", c.name.c_str(), dev);
    EXPECT_LE(dev, kReturnTol) << c.name;
  }
}

TEST(TextureEdit, TZeroIsTheFilterCommandsResult) {
  const test::BumpyCase c = test::bumpy_sphere(4, 10.0, 1.0);
  for (const double lambda : {0.0, 0.5}) {
    TextureEditParams p;
    p.t = {0.0};
    p.filter = filter_params(3.0);
    p.reconstruct.lambda = lambda;
    const TextureEditResult r = texture_edit(c.textured, p);
    // `rgnf filter`'s path: the filter on precomputed face data, then VertexUpdater::solve.
    const FilterResult f = rolling_guidance_filter(face_centroids(c.textured), face_normals(c.textured),
                                                   face_areas(c.textured), 3.0 * mean_edge_length(c.textured),
                                                   p.filter);
    ASSERT_EQ(f.normals, r.filtered_normals);
    const VertexUpdater updater(c.textured, p.reconstruct);
    const RowMatrixX3d expected = updater.solve(f.normals);
    const double dev = max_dev_rel(r.positions[0], expected);
    std::printf("[figure] t = 0, lambda = %.1f vs the filter path: max deviation %.3g of the diagonal\n", lambda, dev);
    EXPECT_LE(dev, kSamePathTol);
  }
}

TEST(TextureEdit, ResultIsAffineInT) {
  // E_Edit's minimiser is linear in its targets: x(t) = t x(1) + (1 - t) x(0), whatever t.
  const test::BumpyCase c = test::bumpy_cube(10, 2, 1.0);
  TextureEditParams p;
  p.t = {0.0, 1.0, -1.0, 0.5, 3.0};
  p.filter = filter_params(3.0);
  const TextureEditResult r = texture_edit(c.textured, p);
  ASSERT_EQ(r.positions.size(), p.t.size());
  for (size_t k = 2; k < p.t.size(); ++k) {
    const double t = p.t[k];
    const RowMatrixX3d expected = t * r.positions[1] + (1.0 - t) * r.positions[0];
    EXPECT_LE(max_dev_rel(r.positions[k], expected), 1e-10) << "t = " << t;
  }
}

TEST(TextureEdit, SeveralTValuesShareOneFactorisation) {
  // edit_positions against a reconstructor made once gives what texture_edit gives per t.
  const test::BumpyCase c = test::bumpy_sphere(3, 8.0, 1.0);
  TextureEditParams p;
  p.t = {2.0, -1.0};
  p.filter = filter_params(3.0);
  const TextureEditResult r = texture_edit(c.textured, p);
  const PoissonReconstructor rec(c.textured, p.reconstruct);
  const EditGradients g = edit_gradients(rec, r.filtered_normals);
  for (size_t k = 0; k < p.t.size(); ++k) {
    EXPECT_EQ(edit_positions(rec, g, p.t[k]), r.positions[k]) << "t = " << p.t[k];
  }
  EXPECT_EQ(blend_gradients(g, 0.0), g.filtered);  // t = 0: ∇f̂ bit for bit
  EXPECT_EQ(blend_gradients(g, 1.0), g.reference);
}

struct HeightFigures {
  double slope, peak_ratio;
};

/// Heights of X over the case's base against the input's: least-squares slope, and the mean
/// height at the input's top-decile bump vertices over the input's mean there.
HeightFigures height_figures(const test::BumpyCase& c, const RowMatrixX3d& X) {
  const VectorXd h_in = test::heights(c, c.textured.V), h = test::heights(c, X);
  std::vector<double> sorted(h_in.data(), h_in.data() + h_in.size());
  std::sort(sorted.begin(), sorted.end());
  const double cut = sorted[static_cast<size_t>(0.9 * static_cast<double>(sorted.size()))];
  double top_in = 0.0, top = 0.0;
  for (Index v = 0; v < h.size(); ++v) {
    if (h_in[v] < cut) continue;
    top_in += h_in[v];
    top += h[v];
  }
  return {test::slope(h_in, h), top / top_in};
}

TEST(TextureEdit, BumpHeightScalesWithT) {
  // Zero-mean bumps (bumps and dimples, about 4 edge lengths across, half an edge length high) on
  // a unit sphere: the filter at σs = 4 removes them (its normals are 0.3° off the base's), so the
  // heights above the true base scale with t. λ = 0: E_smooth (λ > 0) also smooths the kept
  // texture, see the next test.
  const test::BumpyCase c = test::bumpy_sphere(5, 24.0, 0.5);
  TextureEditParams p;
  p.t = {0.0, 1.0, 0.5, 2.0, -1.0};
  p.filter = filter_params(4.0);
  p.reconstruct.lambda = 0.0;
  const TextureEditResult r = texture_edit(c.textured, p);
  for (size_t k = 0; k < p.t.size(); ++k) {
    const HeightFigures h = height_figures(c, r.positions[k]);
    std::printf("[figure] %s k=24 a=0.5le sigma_s=4 lambda=0: t = %+.1f: height slope %+.3f, peak height ratio %+.3f\n",
                c.name.c_str(), p.t[k], h.slope, h.peak_ratio);
    const double t = p.t[k];
    if (t == 0.0) {
      EXPECT_LT(std::abs(h.slope), 0.05) << "the texture is not removed";
    } else if (t == -1.0) {
      // Bumps become dents of about the same depth (and dimples become bumps).
      EXPECT_NEAR(h.slope, -1.0, 0.1);
      EXPECT_NEAR(h.peak_ratio, -1.0, 0.15);
    } else {
      EXPECT_NEAR(h.slope / t, 1.0, kHeightScaleTol) << "t = " << t;
      EXPECT_NEAR(h.peak_ratio / t, 1.0, kHeightScaleTol) << "t = " << t;
    }
  }
}

TEST(TextureEdit, HeightFiguresOnOtherCases) {
  // Reported, loosely checked: outward-only bumps on a cube (the filter's 1-2° residual integrates
  // over a cube side into ~0.2 of the bump height at t = 0), and the default λ = 0.5, whose
  // smoothness term also flattens the texture that t keeps.
  struct Run {
    test::BumpyCase c;
    double lambda;
  };
  for (const Run& run : {Run{test::bumpy_cube(24, 6, 1.0), 0.0}, Run{test::bumpy_cube(24, 6, 1.0), 0.5},
                         Run{test::bumpy_sphere(5, 24.0, 0.5), 0.5}}) {
    TextureEditParams p;
    p.t = {0.0, 1.0, 0.5, 2.0, -1.0};
    p.filter = filter_params(4.0);
    p.reconstruct.lambda = run.lambda;
    const TextureEditResult r = texture_edit(run.c.textured, p);
    std::printf("[figure] %s lambda=%.1f: height slope", run.c.name.c_str(), run.lambda);
    std::vector<double> slopes;
    for (size_t k = 0; k < p.t.size(); ++k) {
      slopes.push_back(height_figures(run.c, r.positions[k]).slope);
      std::printf("  t=%+.1f: %+.3f", p.t[k], slopes.back());
    }
    std::printf("\n");
    EXPECT_LT(slopes[0], slopes[2]);  // more t, more texture
    EXPECT_LT(slopes[2], slopes[1]);
    EXPECT_LT(slopes[1], slopes[3]);
    EXPECT_LT(slopes[4], 0.0);  // engraved
  }
}

TEST(TextureEdit, RejectsBadParameters) {
  const TriMesh m = icosphere(1);
  TextureEditParams p;
  p.t = {};
  EXPECT_THROW(texture_edit(m, p), InvalidInputError);
  p.t = {std::nan("")};
  EXPECT_THROW(texture_edit(m, p), InvalidInputError);
  p.t = {2.0 * kMaxEditT};
  EXPECT_THROW(texture_edit(m, p), InvalidInputError);
  p.t = {1.0};
  p.reconstruct.update = UpdateMethod::kSun;
  EXPECT_THROW(texture_edit(m, p), InvalidInputError);
  const PoissonReconstructor rec(m);
  const EditGradients g = edit_gradients(rec, face_normals(m));
  EXPECT_THROW(blend_gradients(g, VectorXd::Zero(3)), InvalidInputError);
  EXPECT_THROW(edit_gradients(rec, RowMatrixX3d::Zero(2, 3)), InvalidInputError);
}

}  // namespace
}  // namespace rgnf
