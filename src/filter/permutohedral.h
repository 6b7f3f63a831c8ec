#pragma once
// The permutohedral lattice of Adams, Baek and Davis (2010, "Fast high-dimensional filtering using
// the permutohedral lattice") in d = 6: the geometric part shared by the lattice backend and its
// tests. A point x (already divided by the kernel σ per coordinate) is elevated onto the hyperplane
// Σ y = 0 of R^7, scaled by (d+1)·sqrt(2/3) so that splat + blur + slice has unit variance per
// coordinate; the enclosing simplex has 7 vertices (remainders r = 0..6), each a lattice point
// whose 7 coordinates are all ≡ r (mod 7) and sum to 0, so the first 6 coordinates (the key)
// determine it. Keys are int32: the published code used int16 keys, which wrap silently once a
// point lies more than about 5700 σ from the origin and then alias distant vertices.

#include <cstdint>

namespace rgnf::detail {

inline constexpr int kLatticeDim = 6;                  // d
inline constexpr int kLatticeVertices = kLatticeDim + 1;  // simplex vertices and blur directions

/// Largest |elevated coordinate| accepted. Elevation runs in float (as published): at 2^22 its
/// resolution is 0.5 of a lattice spacing of 7, beyond which barycentric weights are meaningless.
/// Scaled coordinates up to about 2^22 / 15 ≈ 2.8e5 σ stay inside; int32 keys never overflow there.
inline constexpr float kLatticeMaxElevated = 4194304.0f;

/// Elevation scale per input coordinate: 1/sqrt((i+1)(i+2)) makes the elevation an isometry onto
/// the hyperplane, (d+1)·sqrt(2/3) offsets the variance of splat + blur + slice (Adams et al. 2010).
inline constexpr float kElevationScale[kLatticeDim] = {
    7.0f * 0.816496581f / 1.414213562f, 7.0f * 0.816496581f / 2.449489743f, 7.0f * 0.816496581f / 3.464101615f,
    7.0f * 0.816496581f / 4.472135955f, 7.0f * 0.816496581f / 5.477225575f, 7.0f * 0.816496581f / 6.480740698f};

/// Elevated point y (7 coordinates, Σ y = 0) of x: y_d = -d cf_{d-1}, y_i = y_{i+1} - i cf_{i-1} +
/// (i+2) cf_i, y_0 = y_1 + 2 cf_0 with cf_i = x_i kElevationScale[i].
inline void lattice_elevate(const float x[kLatticeDim], float y[kLatticeVertices]) {
  float cf[kLatticeDim];
  for (int i = 0; i < kLatticeDim; ++i) cf[i] = x[i] * kElevationScale[i];
  y[kLatticeDim] = -kLatticeDim * cf[kLatticeDim - 1];
  for (int i = kLatticeDim - 1; i > 0; --i) y[i] = y[i + 1] - i * cf[i - 1] + (i + 2) * cf[i];
  y[0] = y[1] + 2 * cf[0];
}

/// Simplices of up to kMax points, structure of arrays by remainder r and key coordinate c.
struct SimplexBlock {
  static constexpr int kMax = 64;
  static constexpr int kKeyStride = kMax;  // distance between key coordinates of a point
  alignas(64) std::int32_t key_rows[kLatticeVertices][kLatticeDim][kKeyStride];
  alignas(64) std::uint32_t hash[kLatticeVertices][kMax];  // lattice_hash of the key
  alignas(64) float weight[kLatticeVertices][kMax];        // barycentric weight of vertex r
  alignas(64) float max_abs_elevated[kMax];                // for the range check

  /// Coordinate c of the key of vertex r, point k: key(r, c)[k] (also key(r, 0)[k + c kKeyStride]).
  std::int32_t* key(int r, int c) { return key_rows[r][c]; }
  const std::int32_t* key(int r, int c) const { return key_rows[r][c]; }
};

/// The enclosing simplex of points k < n given as coordinates x[c][k] (c < 6; every x[c] readable
/// up to a multiple of SimplexBlock::kMax), in SIMD: elevation, the nearest remainder-0 point,
/// the ranks of the differences, then the barycentric weight, key and hash of the vertices of
/// remainder r_begin <= r < r_end only (the other rows of `out` are left as they were).
void lattice_simplices(const float* const x[kLatticeDim], int n, int r_begin, int r_end, SimplexBlock& out);

/// The same for one point, written step by step as in the paper (scalar, for tests).
void lattice_simplex_reference(const float x[kLatticeDim], std::int32_t key[kLatticeVertices][kLatticeDim],
                               float weight[kLatticeVertices]);

/// Multipliers of the key hash (odd, random).
inline constexpr std::uint32_t kLatticeHashMul[kLatticeDim] = {0x9E3779B1u, 0x85EBCA77u, 0xC2B2AE3Du,
                                                               0x27D4EB2Fu, 0x165667B1u, 0xD3A2646Du};

/// Hash of a key: a random linear form (so a neighbour's is the vertex's plus a constant), then
/// the murmur3 finaliser. The SIMD kernel computes the same function lane by lane.
inline std::uint32_t lattice_hash_linear(const std::int32_t* key) {
  std::uint32_t h = 0;
  for (int c = 0; c < kLatticeDim; ++c) h += static_cast<std::uint32_t>(key[c]) * kLatticeHashMul[c];
  return h;
}
inline std::uint32_t lattice_hash_finish(std::uint32_t h) {
  h ^= h >> 16;
  h *= 0x85EBCA6Bu;
  h ^= h >> 13;
  h *= 0xC2B2AE35u;
  h ^= h >> 16;
  return h;
}
inline std::uint32_t lattice_hash(const std::int32_t* key) { return lattice_hash_finish(lattice_hash_linear(key)); }

}  // namespace rgnf::detail
