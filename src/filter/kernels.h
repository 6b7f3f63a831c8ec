#pragma once
// SIMD kernels of the filter backends (Highway, dispatched at run time to the widest instruction
// set of the machine: SSE4, AVX2, AVX-512). Points are in scaled units: position / σs and
// guide / σr, so a pair's weight is exp(-|Δp|²/2 - |Δg|²/2).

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

}  // namespace rgnf::detail
