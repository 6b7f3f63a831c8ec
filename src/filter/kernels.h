#pragma once
// SIMD kernels of the filter backends (Highway, dispatched at run time to the widest instruction
// set of the machine: SSE4, AVX2, AVX-512). Points are in scaled units: position / σs and
// guide / σr, so a pair's weight is exp(-|Δp|²/2 - |Δg|²/2).

#include <cstddef>
#include <cstdint>

namespace rgnf::detail {

/// Structure of arrays in float; every array has at least kKernelPadding readable slots past the
/// last used index.
struct PointArrays {
  const float* px;
  const float* py;
  const float* pz;
  const float* gx;
  const float* gy;
  const float* gz;
  const float* vx;  // signal, area-weighted
  const float* vy;
  const float* vz;
};
inline constexpr int kKernelPadding = 16;

/// For each target k in [t_begin, t_end) (indices into `targets`), sums
/// w(target, j) · v_j over the sources j in the half-open `ranges` (pairs [b, e) into `sources`),
/// keeping only pairs with |Δp|² <= r2. With use_guide false the range term is dropped (n^k = 0).
/// Writes the three sums to out[3 (k - t_begin) + c].
void exact_sums(const PointArrays& targets, std::int32_t t_begin, std::int32_t t_end, const PointArrays& sources,
                const std::int32_t* ranges, int num_ranges, float r2, bool use_guide, double* out);

/// Floats per cluster record: centre (6), upper Cholesky factor U of I - Σ row by row (21), V0 (3),
/// M1 row-major 3x6 (18), |V0| (1), padding (3).
inline constexpr int kClusterRecord = 52;

/// Cluster sums for n targets: targets holds 6 blocks of `stride` floats (scaled position, guide;
/// stride >= n + kKernelPadding). For every target and record r:
///   x = target - centre,  w = exp(-|U x|² / 2),  S += w (V0 + M1 x),  M += w |V0|.
/// Writes S (3 blocks) and M (1 block) into sums (4 blocks of `stride`). With use_guide false the
/// guide coordinates of targets and records must be zero (the Gaussian iteration) and a cheaper
/// 3-D kernel runs.
/// Records first, first + kClusterRecord, ... (count of them).
struct RecordRun {
  const float* first;
  std::int32_t count;
};
void cluster_sums(const float* targets, size_t stride, int n, const RecordRun* runs, int num_runs, float* sums,
                  bool use_guide);

/// Damped moments of a cluster about its centre mu (6 floats) over the sources in the half-open
/// `ranges` (pairs [b, e) into `s`, weights `area`): with δ = p_j - mu and w_j = exp(-|δ|²/2), ADDS
/// Σ w v (acc[0..2]), Σ w v δᵀ (acc[3..20], 3x6 row-major), Σ a w δ δᵀ (acc[21..41], upper triangle
/// row by row) and Σ a w (acc[42]). Float lanes within a range, double across ranges.
inline constexpr int kMomentCount = 43;
void cluster_moments(const PointArrays& s, const float* area, const std::int32_t* ranges, int num_ranges,
                     const float* mu, double* acc);

}  // namespace rgnf::detail
