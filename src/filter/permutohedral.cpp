// Permutohedral simplex search in SIMD (Highway, dispatched at run time) and its scalar reference.
// This file is compiled once per SIMD target (foreach_target.h).
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "filter/permutohedral.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep

#include <hwy/highway.h>

#include "filter/permutohedral.h"


HWY_BEFORE_NAMESPACE();
namespace rgnf::detail::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

template <class D>
HWY_INLINE void SimplexLanes(D d, const float* const x[kLatticeDim], int k, int r_begin, int r_end, SimplexBlock& out) {
  constexpr int kD = kLatticeDim;
  const hn::RebindToSigned<D> di;
  const hn::RebindToUnsigned<D> du;
  using VF = hn::Vec<D>;
  using VI = hn::Vec<decltype(di)>;

  VF cf[kD];
  for (int c = 0; c < kD; ++c) cf[c] = hn::Mul(hn::LoadU(d, x[c] + k), hn::Set(d, kElevationScale[c]));
  // Elevation onto Σ y = 0: y_d = -d cf_{d-1}, y_i = y_{i+1} - i cf_{i-1} + (i+2) cf_i, y_0 = y_1 + 2 cf_0.
  VF e[kD + 1];
  e[kD] = hn::Mul(hn::Set(d, -static_cast<float>(kD)), cf[kD - 1]);
  for (int i = kD - 1; i > 0; --i)
    e[i] = hn::MulAdd(hn::Set(d, static_cast<float>(i + 2)), cf[i],
                      hn::NegMulAdd(hn::Set(d, static_cast<float>(i)), cf[i - 1], e[i + 1]));
  e[0] = hn::MulAdd(hn::Set(d, 2.0f), cf[0], e[1]);

  // Nearest remainder-0 point coordinate by coordinate (ties down, as published); its coordinate
  // sum / (d+1) says how far off the hyperplane it is.
  const VF seventh = hn::Set(d, 1.0f / 7.0f), seven = hn::Set(d, 7.0f);
  VI g[kD + 1], rank[kD + 1];
  VF diff[kD + 1];
  VI sum = hn::Zero(di);
  VF max_abs = hn::Zero(d);
  for (int i = 0; i <= kD; ++i) {
    max_abs = hn::Max(max_abs, hn::Abs(e[i]));
    const VF v = hn::Mul(e[i], seventh);
    const VF lo = hn::Floor(v), hi = hn::Ceil(v);
    const auto up = hn::Lt(hn::Sub(hn::Mul(hi, seven), e[i]), hn::Sub(e[i], hn::Mul(lo, seven)));
    const VI rd = hn::ConvertTo(di, hn::IfThenElse(up, hi, lo));
    sum = hn::Add(sum, rd);
    g[i] = hn::Mul(rd, hn::Set(di, 7));
    diff[i] = hn::Sub(e[i], hn::ConvertTo(d, g[i]));
    rank[i] = hn::Zero(di);
  }
  // Rank of each difference (ties to the later coordinate).
  const VI one = hn::Set(di, 1);
  for (int i = 0; i < kD; ++i)
    for (int j = i + 1; j <= kD; ++j) {
      const VI m = hn::VecFromMask(di, hn::RebindMask(di, hn::Lt(diff[i], diff[j])));  // -1 where diff_i < diff_j
      rank[i] = hn::Sub(rank[i], m);
      rank[j] = hn::Add(rank[j], hn::Add(one, m));
    }
  // Back onto the hyperplane: shift the ranks by the sum; ranks leaving [0, d] move their
  // coordinate by ∓(d+1).
  const VI d1 = hn::Set(di, kD + 1), dmax = hn::Set(di, kD);
  for (int i = 0; i <= kD; ++i) {
    VI r = hn::Add(rank[i], sum);
    const auto over = hn::Gt(r, dmax), under = hn::Lt(r, hn::Zero(di));
    r = hn::IfThenElse(over, hn::Sub(r, d1), hn::IfThenElse(under, hn::Add(r, d1), r));
    g[i] = hn::IfThenElse(over, hn::Sub(g[i], d1), hn::IfThenElse(under, hn::Add(g[i], d1), g[i]));
    rank[i] = r;
    diff[i] = hn::Mul(hn::Sub(e[i], hn::ConvertTo(d, g[i])), seventh);
  }
  // Barycentric weights: with s_q the (scaled) difference of rank q, b_0 = 1 + s_d - s_0 and
  // b_r = s_{d-r} - s_{d+1-r}.
  VF s[kD + 1];
  for (int q = 0; q <= kD; ++q) {
    s[q] = hn::Zero(d);
    const VI vq = hn::Set(di, q);
    for (int i = 0; i <= kD; ++i) s[q] = hn::Add(s[q], hn::IfThenElseZero(hn::RebindMask(d, hn::Eq(rank[i], vq)), diff[i]));
  }
  for (int r = r_begin; r < r_end; ++r)
    hn::Store(r == 0 ? hn::Add(hn::Set(d, 1.0f), hn::Sub(s[kD], s[0])) : hn::Sub(s[kD - r], s[kD + 1 - r]), d, out.weight[r] + k);
  hn::Store(max_abs, d, out.max_abs_elevated + k);

  // Vertex r: coordinate c is g_c + r, or g_c + r - (d+1) where rank_c > d - r.
  for (int r = r_begin; r < r_end; ++r) {
    const VI plain = hn::Set(di, r), wrapped = hn::Set(di, r - (kD + 1)), limit = hn::Set(di, kD - r);
    auto h = hn::Zero(du);
    for (int c = 0; c < kD; ++c) {
      const VI key = hn::Add(g[c], hn::IfThenElse(hn::Gt(rank[c], limit), wrapped, plain));
      hn::Store(key, di, out.key(r, c) + k);
      h = hn::Add(h, hn::Mul(hn::BitCast(du, key), hn::Set(du, kLatticeHashMul[c])));
    }
    h = hn::Xor(h, hn::ShiftRight<16>(h));
    h = hn::Mul(h, hn::Set(du, 0x85EBCA6Bu));
    h = hn::Xor(h, hn::ShiftRight<13>(h));
    h = hn::Mul(h, hn::Set(du, 0xC2B2AE35u));
    h = hn::Xor(h, hn::ShiftRight<16>(h));
    hn::Store(h, du, out.hash[r] + k);
  }
}

void LatticeSimplices(const float* const x[kLatticeDim], int n, int r_begin, int r_end, SimplexBlock& out) {
  const hn::ScalableTag<float> d;
  const int lanes = static_cast<int>(hn::Lanes(d));
  for (int k = 0; k < n; k += lanes) SimplexLanes(d, x, k, r_begin, r_end, out);
}

}  // namespace rgnf::detail::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
#include <cmath>
#include <cstring>

namespace rgnf::detail {
HWY_EXPORT(LatticeSimplices);

void lattice_simplices(const float* const x[kLatticeDim], int n, int r_begin, int r_end, SimplexBlock& out) {
  HWY_DYNAMIC_DISPATCH(LatticeSimplices)(x, n, r_begin, r_end, out);
}

void lattice_simplex_reference(const float x[kLatticeDim], std::int32_t key[kLatticeVertices][kLatticeDim],
                               float weight[kLatticeVertices]) {
  constexpr int kD = kLatticeDim;
  float elevated[kD + 1];
  lattice_elevate(x, elevated);

  int greedy[kD + 1], rank[kD + 1];
  int sum = 0;
  for (int i = 0; i <= kD; ++i) {
    const float v = elevated[i] / (kD + 1);
    const float up = std::ceil(v) * (kD + 1), down = std::floor(v) * (kD + 1);
    greedy[i] = static_cast<int>(up - elevated[i] < elevated[i] - down ? up : down);
    sum += greedy[i];
  }
  sum /= kD + 1;
  std::memset(rank, 0, sizeof rank);
  for (int i = 0; i < kD; ++i)
    for (int j = i + 1; j <= kD; ++j) {
      if (elevated[i] - greedy[i] < elevated[j] - greedy[j]) ++rank[i];
      else ++rank[j];
    }
  if (sum > 0) {
    for (int i = 0; i <= kD; ++i) {
      if (rank[i] >= kD + 1 - sum) {
        greedy[i] -= kD + 1;
        rank[i] += sum - (kD + 1);
      } else {
        rank[i] += sum;
      }
    }
  } else if (sum < 0) {
    for (int i = 0; i <= kD; ++i) {
      if (rank[i] < -sum) {
        greedy[i] += kD + 1;
        rank[i] += kD + 1 + sum;
      } else {
        rank[i] += sum;
      }
    }
  }
  float bary[kD + 2] = {};
  for (int i = 0; i <= kD; ++i) {
    const float t = (elevated[i] - greedy[i]) / (kD + 1);
    bary[kD - rank[i]] += t;
    bary[kD + 1 - rank[i]] -= t;
  }
  bary[0] += 1.0f + bary[kD + 1];
  for (int r = 0; r <= kD; ++r) {
    weight[r] = bary[r];
    for (int c = 0; c < kD; ++c) key[r][c] = greedy[c] + (rank[c] <= kD - r ? r : r - (kD + 1));
  }
}

}  // namespace rgnf::detail
#endif
