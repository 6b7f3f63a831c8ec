// The lattice backend (permutohedral lattice of Adams et al. 2010, as the paper used it): the SIMD
// simplex search against the published algorithm, invariants of the filter, and its (approximate)
// agreement with the exact backend within documented, loose bounds.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <array>
#include <vector>

#include <gtest/gtest.h>

#include "../../src/filter/permutohedral.h"  // white-box: the simplex kernel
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

using detail::kLatticeDim;
using detail::kLatticeVertices;

FilterParams params(double ss, double sr, int it, int threads = 0) {
  FilterParams p;
  p.sigma_s = ss;
  p.sigma_r = sr;
  p.iterations = it;
  p.backend = FilterBackend::kLattice;
  p.threads = threads;
  return p;
}

// Eq. 1's first iteration (a Gaussian of the area-weighted normals) by brute force, in double.
RowMatrixX3d gaussian(const TriMesh& m, double sigma_s_rel) {
  const RowMatrixX3d C = face_centroids(m), N = face_normals(m);
  const VectorXd A = face_areas(m);
  const double ss = sigma_s_rel * mean_edge_length(m);
  RowMatrixX3d out(m.F.rows(), 3);
  for (Index i = 0; i < m.F.rows(); ++i) {
    Eigen::RowVector3d s = Eigen::RowVector3d::Zero();
    for (Index j = 0; j < m.F.rows(); ++j) s += A(j) * std::exp(-(C.row(i) - C.row(j)).squaredNorm() / (2 * ss * ss)) * N.row(j);
    out.row(i) = s.normalized();
  }
  return out;
}

// --- the simplex kernel -------------------------------------------------------------------------

// Points in units of σ: random ones over a wide range, lattice-aligned and tied ones, far ones.
std::vector<std::array<float, kLatticeDim>> kernel_points() {
  Rng rng(20240611);
  std::vector<std::array<float, kLatticeDim>> pts;
  for (int k = 0; k < 3000; ++k) {
    std::array<float, kLatticeDim> x;
    const double range = k < 1000 ? 3.0 : k < 2000 ? 300.0 : 3e4;
    for (float& v : x) v = static_cast<float>(rng.uniform(-range, range));
    pts.push_back(x);
  }
  for (int k = 0; k < 200; ++k) {  // ties: few distinct coordinate values, zeros (the Gaussian iteration)
    std::array<float, kLatticeDim> x{};
    for (int c = 0; c < 3; ++c) x[c] = static_cast<float>(static_cast<int>(rng.uniform(-4, 4)));
    if (k % 2) for (int c = 3; c < 6; ++c) x[c] = x[c - 3];
    pts.push_back(x);
  }
  return pts;
}

TEST(LatticeSimplex, SimdMatchesPublishedAlgorithm) {
  const auto pts = kernel_points();
  constexpr int kMax = detail::SimplexBlock::kMax;
  std::vector<float> soa(kLatticeDim * kMax);
  detail::SimplexBlock blk;
  int compared = 0, near_ties = 0;
  for (size_t b = 0; b < pts.size(); b += kMax) {
    const int n = static_cast<int>(std::min<size_t>(kMax, pts.size() - b));
    std::fill(soa.begin(), soa.end(), 0.0f);
    for (int k = 0; k < n; ++k)
      for (int c = 0; c < kLatticeDim; ++c) soa[c * kMax + k] = pts[b + k][c];
    const float* x[kLatticeDim];
    for (int c = 0; c < kLatticeDim; ++c) x[c] = soa.data() + c * kMax;
    detail::lattice_simplices(x, n, 0, kLatticeVertices, blk);
    for (int k = 0; k < n; ++k) {
      std::int32_t key[kLatticeVertices][kLatticeDim];
      float w[kLatticeVertices];
      detail::lattice_simplex_reference(pts[b + k].data(), key, w);
      for (int r = 0; r < kLatticeVertices; ++r) {
        bool same = true;
        for (int c = 0; c < kLatticeDim; ++c) same = same && blk.key(r, c)[k] == key[r][c];
        // Differences may round differently (FMA): a near-tie of two ranks then picks the other of
        // two simplices sharing a face, and the vertex that differs has (near) zero weight.
        // Float rounding of the elevation (a few ulp of the largest coordinate, over d+1).
        const float tol = 1e-5f + 2e-7f * blk.max_abs_elevated[k];
        if (!same) {
          ++near_ties;
          EXPECT_LT(std::abs(w[r]), 10 * tol) << "point " << b + k << " vertex " << r;
          EXPECT_LT(std::abs(blk.weight[r][k]), 10 * tol) << "point " << b + k << " vertex " << r;
          continue;
        }
        ++compared;
        EXPECT_NEAR(blk.weight[r][k], w[r], tol) << "point " << b + k << " vertex " << r;
        EXPECT_EQ(blk.hash[r][k], detail::lattice_hash(key[r]));
      }
    }
  }
  EXPECT_GT(compared, 20000);
  EXPECT_LT(near_ties, 50);
}

TEST(LatticeSimplex, VerticesEncloseThePoint) {
  const auto pts = kernel_points();
  for (size_t i = 0; i < pts.size(); ++i) {
    std::int32_t key[kLatticeVertices][kLatticeDim];
    float w[kLatticeVertices];
    detail::lattice_simplex_reference(pts[i].data(), key, w);
    float y[kLatticeVertices];
    detail::lattice_elevate(pts[i].data(), y);
    double sum_w = 0.0, recon[kLatticeVertices] = {};
    for (int r = 0; r < kLatticeVertices; ++r) {
      ASSERT_GE(w[r], -1e-5f);
      sum_w += w[r];
      std::int64_t last = 0;
      for (int c = 0; c < kLatticeDim; ++c) {
        // Vertex r is a remainder-r lattice point: every coordinate ≡ r (mod d+1), sum 0.
        ASSERT_EQ(((key[r][c] - r) % 7 + 7) % 7, 0);
        last -= key[r][c];
        recon[c] += static_cast<double>(w[r]) * key[r][c];
      }
      ASSERT_EQ(((last - r) % 7 + 7) % 7, 0);
      recon[kLatticeDim] += static_cast<double>(w[r]) * static_cast<double>(last);
    }
    EXPECT_NEAR(sum_w, 1.0, 1e-5);
    // The barycentric combination of the vertices is the elevated point.
    double ymax = 1.0;
    for (float v : y) ymax = std::max(ymax, static_cast<double>(std::abs(v)));
    for (int c = 0; c < kLatticeVertices; ++c) EXPECT_NEAR(recon[c], y[c], 3e-6 * ymax + 1e-4) << "point " << i;
  }
}

// --- a plain transcription of the published method --------------------------------------------

// Eq. 1 with the lattice exactly as Adams et al. describe it (std::map for the hash table, blur by
// key lookups of both neighbours, the published scalar simplex search), int32 keys, no reordering.
RowMatrixX3d reference_lattice(const TriMesh& m, double sigma_s_rel, double sigma_r, int iterations) {
  using Key = std::array<std::int32_t, kLatticeDim>;
  const RowMatrixX3d C = face_centroids(m), N = face_normals(m);
  const VectorXd A = face_areas(m);
  const double ss = sigma_s_rel * mean_edge_length(m);
  const Index nf = m.F.rows();
  const Eigen::RowVector3d centre = 0.5 * (C.colwise().minCoeff() + C.colwise().maxCoeff());
  const double mean_area = A.mean();
  RowMatrixX3d guide = RowMatrixX3d::Zero(nf, 3), out(nf, 3);
  for (int it = 0; it < iterations; ++it) {
    std::map<Key, int> index;
    std::vector<Key> keys;
    std::vector<std::array<float, 4>> val;
    std::vector<std::array<std::pair<int, float>, kLatticeVertices>> replay(static_cast<size_t>(nf));
    for (Index i = 0; i < nf; ++i) {
      float x[kLatticeDim];
      for (int c = 0; c < 3; ++c) {
        x[c] = static_cast<float>((C(i, c) - centre(c)) / ss);
        x[3 + c] = it == 0 ? 0.0f : static_cast<float>(guide(i, c) / sigma_r);
      }
      std::int32_t key[kLatticeVertices][kLatticeDim];
      float w[kLatticeVertices];
      detail::lattice_simplex_reference(x, key, w);
      const double a = A(i) / mean_area;
      const float v[4] = {static_cast<float>(N(i, 0) * a), static_cast<float>(N(i, 1) * a),
                          static_cast<float>(N(i, 2) * a), static_cast<float>(a)};
      for (int r = 0; r < kLatticeVertices; ++r) {
        Key k;
        std::copy(key[r], key[r] + kLatticeDim, k.begin());
        const auto [pos, fresh] = index.emplace(k, static_cast<int>(keys.size()));
        if (fresh) {
          keys.push_back(k);
          val.push_back({0, 0, 0, 0});
        }
        for (int c = 0; c < 4; ++c) val[pos->second][c] += w[r] * v[c];
        replay[i][r] = {pos->second, w[r]};
      }
    }
    std::vector<std::array<float, 4>> next(val.size());
    for (int j = 0; j < kLatticeVertices; ++j) {
      for (size_t v = 0; v < keys.size(); ++v) {
        Key n1 = keys[v], n2 = keys[v];
        for (int c = 0; c < kLatticeDim; ++c) {
          n1[c] += 1;
          n2[c] -= 1;
        }
        if (j < kLatticeDim) {
          n1[j] -= kLatticeVertices;
          n2[j] += kLatticeVertices;
        }
        const auto a = index.find(n1), b = index.find(n2);
        for (int c = 0; c < 4; ++c)
          next[v][c] = 0.5f * val[v][c] + 0.25f * ((a == index.end() ? 0.0f : val[a->second][c]) +
                                                   (b == index.end() ? 0.0f : val[b->second][c]));
      }
      val.swap(next);
    }
    for (Index i = 0; i < nf; ++i) {
      float s[4] = {0, 0, 0, 0};
      for (const auto& [id, w] : replay[i])
        for (int c = 0; c < 4; ++c) s[c] += w * val[id][c];
      out.row(i) = Eigen::RowVector3d(s[0], s[1], s[2]).normalized();
    }
    guide = out;
  }
  return out;
}

// The backend is the published method: it matches the transcription up to float summation order
// (faces are splatted in another order) and near-ties of the SIMD simplex search.
TEST(LatticeBackend, MatchesPlainTranscriptionOfThePublishedMethod) {
  for (const TriMesh& m : {sine_bumped_sphere(4, 0.05, 12), sine_bumped_cube(12, 0.1, 3)}) {
    for (int iterations : {1, 3}) {
      const RowMatrixX3d ref = reference_lattice(m, 3.0, 0.3, iterations);
      const RowMatrixX3d got = rolling_guidance_filter(m, params(3.0, 0.3, iterations)).normals;
      const AngleStats st = angle_stats(ref, got);
      std::printf("  faces %5ld, %d iteration(s): mean %.2e  max %.2e deg\n", static_cast<long>(m.F.rows()), iterations,
                  st.mean, st.max);
      EXPECT_LT(st.mean, 1e-4) << iterations;
      EXPECT_LT(st.max, 1e-2) << iterations;
    }
  }
}

// --- the filter -----------------------------------------------------------------------------------

TEST(LatticeBackend, PlaneStaysPlane) {
  const TriMesh m = grid_plane(40);
  const RowMatrixX3d n = rolling_guidance_filter(m, params(4.0, 0.3, 5)).normals;
  for (Index f = 0; f < n.rows(); ++f) ASSERT_NEAR(n(f, 2), 1.0, 1e-6);
}

TEST(LatticeBackend, DegenerateFacesGiveNoNaN) {
  TriMesh m = sine_bumped_cube(10, 0.1, 3);
  for (Index f : {3, 40, 77, 500}) m.V.row(m.F(f, 1)) = m.V.row(m.F(f, 0));
  const RowMatrixX3d n = rolling_guidance_filter(m, params(3.0, 0.3, 5)).normals;
  EXPECT_TRUE(n.allFinite());
  for (Index f = 0; f < n.rows(); ++f) EXPECT_NEAR(n.row(f).norm(), 1.0, 1e-9);
}

TEST(LatticeBackend, DeterministicForAnyThreadCount) {
  const TriMesh m = sine_bumped_sphere(5, 0.05, 12);
  const RowMatrixX3d a = rolling_guidance_filter(m, params(4.0, 0.3, 3, 1)).normals;
  for (int threads : {2, 3, 5, 8, 16}) {
    const RowMatrixX3d b = rolling_guidance_filter(m, params(4.0, 0.3, 3, threads)).normals;
    EXPECT_TRUE((a.array() == b.array()).all()) << threads << " threads";
  }
}

// With σr = ∞ the guide never enters: every iteration is the first (a Gaussian), bit for bit.
TEST(LatticeBackend, InfiniteSigmaRRepeatsTheGaussianIteration) {
  const TriMesh m = sine_bumped_cube(12, 0.15, 3);
  const RowMatrixX3d it1 = rolling_guidance_filter(m, params(3.0, 0.3, 1)).normals;
  const RowMatrixX3d inf3 = rolling_guidance_filter(m, params(3.0, std::numeric_limits<double>::infinity(), 3)).normals;
  EXPECT_TRUE((it1.array() == inf3.array()).all());
}

// Share of faces whose angle exceeds `deg`.
double share_above(const RowMatrixX3d& a, const RowMatrixX3d& b, double deg) {
  Index n = 0;
  for (Index i = 0; i < a.rows(); ++i) {
    const Eigen::RowVector3d x = a.row(i), y = b.row(i);
    n += std::atan2(x.cross(y).norm(), x.dot(y)) * 180.0 / M_PI > deg;
  }
  return static_cast<double>(n) / static_cast<double>(a.rows());
}

struct Case {
  const char* name;
  TriMesh mesh;
  double sigma_s;
  double max_mean;   // bounds on the angle to the exact result, degrees: about 1.5x what was measured
  double max_angle;  // (or the share of faces beyond 10 degrees)
};

// The Gaussian iteration against the exact one (the exact backend: truncation 3.7e-6 of the weight;
// the brute force agrees with it to 0.02 degrees, test_filter). The lattice's kernel is 5-10% wider
// than σ and a face's total weight depends on where it falls in its simplex. Measured (mean / max,
// degrees): bumpy cube 1.74 / 7.2, bumpy sphere 0.78 / 2.9, coarse bumpy cube at σs = 3 2.88 / 8.5.
TEST(LatticeBackend, GaussianIterationCloseToExactGaussian) {
  const Case cases[] = {{"bumpy cube", sine_bumped_cube(40, 0.08, 8), 5.0, 2.6, 11.0},
                        {"bumpy sphere", sine_bumped_sphere(5, 0.04, 25), 5.0, 1.2, 4.5},
                        {"coarse bumpy cube", sine_bumped_cube(12, 0.15, 3), 3.0, 4.3, 13.0}};
  for (const Case& c : cases) {
    FilterParams pe = params(c.sigma_s, 0.3, 1);
    pe.backend = FilterBackend::kExact;
    const RowMatrixX3d ref = rolling_guidance_filter(c.mesh, pe).normals;
    const RowMatrixX3d got = rolling_guidance_filter(c.mesh, params(c.sigma_s, 0.3, 1)).normals;
    const AngleStats st = angle_stats(ref, got);
    std::printf("  %-18s faces %6ld  sigma_s %.0f  mean %.3f  p99 %.3f  max %.3f deg\n", c.name,
                static_cast<long>(c.mesh.F.rows()), c.sigma_s, st.mean, st.p99, st.max);
    EXPECT_LT(st.mean, c.max_mean) << c.name;
    EXPECT_LT(st.max, c.max_angle) << c.name;
  }
}

// Five rolling iterations against the exact backend on sharp edges and texture: the lattice is an
// approximation (the issue measured 0.15-0.9 degrees mean on real meshes, some sharp-edge faces
// beyond 10); the bounds are loose and documented, they catch a broken lattice, not its nature.
// Measured: bumpy cube mean 2.13, 2.35% of the faces beyond 10 degrees (faces along the cube's
// edges that roll over to the other side: p99 84); bumpy sphere mean 1.49, max 4.5.
TEST(LatticeBackend, RollingIterationsRoughlyMatchExact) {
  const Case cases[] = {{"bumpy cube", sine_bumped_cube(40, 0.08, 8), 5.0, 3.2, 0.035},
                        {"bumpy sphere", sine_bumped_sphere(5, 0.04, 25), 5.0, 2.2, 0.001}};
  for (const Case& c : cases) {
    FilterParams pe = params(c.sigma_s, 0.3, 5);
    pe.backend = FilterBackend::kExact;
    const RowMatrixX3d ex = rolling_guidance_filter(c.mesh, pe).normals;
    const RowMatrixX3d la = rolling_guidance_filter(c.mesh, params(c.sigma_s, 0.3, 5)).normals;
    const AngleStats st = angle_stats(ex, la);
    const double off = share_above(ex, la, 10.0);
    std::printf("  %-12s faces %6ld  mean %.3f  p99 %.3f  max %.3f deg, %.2f%% beyond 10 deg\n", c.name,
                static_cast<long>(c.mesh.F.rows()), st.mean, st.p99, st.max, 100 * off);
    EXPECT_LT(st.mean, c.max_mean) << c.name;
    EXPECT_LT(off, c.max_angle) << c.name;
  }
}

// Two copies of a mesh, the second moved by a lattice vector whose key coordinates are multiples of
// 2^16 (113512 σ along x): with int16 keys both copies would share every lattice vertex and each
// would filter the other's normals. With int32 keys they never meet: changing the far copy's
// normals leaves the near copy's result bit for bit.
TEST(LatticeBackend, FarCopiesDoNotAliasInTheKeys) {
  const TriMesh a = sine_bumped_sphere(3, 0.08, 9);
  const double sigma_s = 2.0 * mean_edge_length(a);
  // Along x, key coordinates 0 and 1 move by ±7 per 7 / kElevationScale[0] σ: 2^16 of those.
  const double shift = 65536.0 * 7.0 / detail::kElevationScale[0] * sigma_s;
  auto pair = [&](bool flip_far) {
    TriMesh m;
    m.V.resize(2 * a.V.rows(), 3);
    m.V << a.V, a.V.rowwise() + Eigen::RowVector3d(shift, 0.0, 0.0);
    m.F.resize(2 * a.F.rows(), 3);
    RowMatrixX3i far = a.F.array() + static_cast<std::int32_t>(a.V.rows());
    if (flip_far) far.col(1).swap(far.col(2));
    m.F << a.F, far;
    return m;
  };
  FilterParams p = params(2.0, 0.3, 4);
  p.sigma_s_abs = sigma_s;
  const RowMatrixX3d x = rolling_guidance_filter(pair(false), p).normals;
  const RowMatrixX3d y = rolling_guidance_filter(pair(true), p).normals;
  const Index nf = a.F.rows();
  EXPECT_TRUE((x.topRows(nf).array() == y.topRows(nf).array()).all());
  EXPECT_FALSE((x.bottomRows(nf).array() == y.bottomRows(nf).array()).all());
  // Far from the origin the float elevation loses bits, not the result: close to the copy alone.
  const RowMatrixX3d alone = rolling_guidance_filter(a, p).normals;
  const AngleStats st = angle_stats(alone, x.topRows(nf));
  EXPECT_LT(st.mean, 0.5);
}

TEST(LatticeBackend, CoordinatesBeyondTheLatticeRangeThrow) {
  const TriMesh m = sine_bumped_cube(4, 0.1, 1);
  EXPECT_THROW(rolling_guidance_filter(m, params(2.0, 1e-9, 2)), InvalidInputError);
}

}  // namespace
}  // namespace rgnf
