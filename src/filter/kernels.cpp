// Highway kernels of the filter; this file is compiled once per SIMD target (foreach_target.h).
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "filter/kernels.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep

#include <hwy/contrib/math/math-inl.h>
#include <hwy/highway.h>

#include "filter/kernels.h"

HWY_BEFORE_NAMESPACE();
namespace rgnf::detail::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// 2^z for z <= 0 (z below -125 flushes towards 0): round, degree-6 polynomial for 2^f on
// [-1/2, 1/2] (relative error 1.5e-7), exponent bits added. Half the cost of a general exp.
template <class D, class V>
HWY_INLINE V Exp2NonPositive(D d, V z) {
  z = hn::Max(z, hn::Set(d, -125.0f));
  const V n = hn::Round(z);
  const V f = hn::Sub(z, n);
  V p = hn::Set(d, 1.540353e-4f);
  p = hn::MulAdd(p, f, hn::Set(d, 1.3333558e-3f));
  p = hn::MulAdd(p, f, hn::Set(d, 9.6181291e-3f));
  p = hn::MulAdd(p, f, hn::Set(d, 5.5504109e-2f));
  p = hn::MulAdd(p, f, hn::Set(d, 2.4022651e-1f));
  p = hn::MulAdd(p, f, hn::Set(d, 6.9314718e-1f));
  p = hn::MulAdd(p, f, hn::Set(d, 1.0f));
  const hn::RebindToSigned<D> di;
  const auto bits = hn::ShiftLeft<23>(hn::ConvertTo(di, n));
  return hn::BitCast(d, hn::Add(hn::BitCast(di, p), bits));
}

// -log2(e) / 2: exp(-e/2) = 2^(e * kNegHalfLog2e).
constexpr float kNegHalfLog2e = -0.72134752f;

template <bool kGuide>
void ExactSumsT(const PointArrays& t, std::int32_t t_begin, std::int32_t t_end, const PointArrays& s,
                const std::int32_t* ranges, int num_ranges, float r2, double* out) {
  const hn::ScalableTag<float> d;
  const size_t lanes = hn::Lanes(d);
  const auto vr2 = hn::Set(d, r2);
  const auto scale = hn::Set(d, kNegHalfLog2e);
  for (std::int32_t k = t_begin; k < t_end; ++k) {
    const auto tx = hn::Set(d, t.px[k]), ty = hn::Set(d, t.py[k]), tz = hn::Set(d, t.pz[k]);
    const auto ux = hn::Set(d, kGuide ? t.gx[k] : 0.f), uy = hn::Set(d, kGuide ? t.gy[k] : 0.f),
               uz = hn::Set(d, kGuide ? t.gz[k] : 0.f);
    auto ax = hn::Zero(d), ay = hn::Zero(d), az = hn::Zero(d);
    for (int r = 0; r < num_ranges; ++r) {
      const std::int32_t b = ranges[2 * r], e = ranges[2 * r + 1];
      for (std::int32_t j = b; j < e; j += static_cast<std::int32_t>(lanes)) {
        const auto dx = hn::Sub(hn::LoadU(d, s.px + j), tx);
        const auto dy = hn::Sub(hn::LoadU(d, s.py + j), ty);
        const auto dz = hn::Sub(hn::LoadU(d, s.pz + j), tz);
        const auto d2 = hn::MulAdd(dz, dz, hn::MulAdd(dy, dy, hn::Mul(dx, dx)));
        auto mask = hn::Le(d2, vr2);
        if (e - j < static_cast<std::int32_t>(lanes)) mask = hn::And(mask, hn::FirstN(d, static_cast<size_t>(e - j)));
        auto e2 = d2;
        if constexpr (kGuide) {
          const auto gx = hn::Sub(hn::LoadU(d, s.gx + j), ux);
          const auto gy = hn::Sub(hn::LoadU(d, s.gy + j), uy);
          const auto gz = hn::Sub(hn::LoadU(d, s.gz + j), uz);
          e2 = hn::MulAdd(gz, gz, hn::MulAdd(gy, gy, hn::MulAdd(gx, gx, e2)));
        }
        const auto w = hn::IfThenElseZero(mask, Exp2NonPositive(d, hn::Mul(e2, scale)));
        ax = hn::MulAdd(w, hn::LoadU(d, s.vx + j), ax);
        ay = hn::MulAdd(w, hn::LoadU(d, s.vy + j), ay);
        az = hn::MulAdd(w, hn::LoadU(d, s.vz + j), az);
      }
    }
    double* o = out + 3 * (k - t_begin);
    o[0] = hn::GetLane(hn::SumOfLanes(d, ax));
    o[1] = hn::GetLane(hn::SumOfLanes(d, ay));
    o[2] = hn::GetLane(hn::SumOfLanes(d, az));
  }
}

void ExactSums(const PointArrays& t, std::int32_t t_begin, std::int32_t t_end, const PointArrays& s,
               const std::int32_t* ranges, int num_ranges, float r2, bool use_guide, double* out) {
  if (use_guide) ExactSumsT<true>(t, t_begin, t_end, s, ranges, num_ranges, r2, out);
  else ExactSumsT<false>(t, t_begin, t_end, s, ranges, num_ranges, r2, out);
}

void ClusterSums(const float* targets, size_t stride, int n, const RecordRun* runs, int num_runs, float* sums) {
  const hn::ScalableTag<float> d;
  const int lanes = static_cast<int>(hn::Lanes(d));
  const auto scale = hn::Set(d, kNegHalfLog2e);
  for (int b = 0; b < n; b += lanes) {
    const auto t0 = hn::LoadU(d, targets + b), t1 = hn::LoadU(d, targets + stride + b),
               t2 = hn::LoadU(d, targets + 2 * stride + b), t3 = hn::LoadU(d, targets + 3 * stride + b),
               t4 = hn::LoadU(d, targets + 4 * stride + b), t5 = hn::LoadU(d, targets + 5 * stride + b);
    auto sx = hn::Zero(d), sy = hn::Zero(d), sz = hn::Zero(d), sm = hn::Zero(d);
    for (int q = 0; q < num_runs; ++q)
    for (const float *r = runs[q].first, *end = r + runs[q].count * kClusterRecord; r != end; r += kClusterRecord) {
      const auto x0 = hn::Sub(t0, hn::Set(d, r[0])), x1 = hn::Sub(t1, hn::Set(d, r[1])),
                 x2 = hn::Sub(t2, hn::Set(d, r[2])), x3 = hn::Sub(t3, hn::Set(d, r[3])),
                 x4 = hn::Sub(t4, hn::Set(d, r[4])), x5 = hn::Sub(t5, hn::Set(d, r[5]));
      // y = U x, U upper triangular stored row by row.
      auto y0 = hn::Mul(hn::Set(d, r[6]), x0);
      y0 = hn::MulAdd(hn::Set(d, r[7]), x1, y0);
      y0 = hn::MulAdd(hn::Set(d, r[8]), x2, y0);
      y0 = hn::MulAdd(hn::Set(d, r[9]), x3, y0);
      y0 = hn::MulAdd(hn::Set(d, r[10]), x4, y0);
      y0 = hn::MulAdd(hn::Set(d, r[11]), x5, y0);
      auto y1 = hn::Mul(hn::Set(d, r[12]), x1);
      y1 = hn::MulAdd(hn::Set(d, r[13]), x2, y1);
      y1 = hn::MulAdd(hn::Set(d, r[14]), x3, y1);
      y1 = hn::MulAdd(hn::Set(d, r[15]), x4, y1);
      y1 = hn::MulAdd(hn::Set(d, r[16]), x5, y1);
      auto y2 = hn::Mul(hn::Set(d, r[17]), x2);
      y2 = hn::MulAdd(hn::Set(d, r[18]), x3, y2);
      y2 = hn::MulAdd(hn::Set(d, r[19]), x4, y2);
      y2 = hn::MulAdd(hn::Set(d, r[20]), x5, y2);
      auto y3 = hn::Mul(hn::Set(d, r[21]), x3);
      y3 = hn::MulAdd(hn::Set(d, r[22]), x4, y3);
      y3 = hn::MulAdd(hn::Set(d, r[23]), x5, y3);
      auto y4 = hn::Mul(hn::Set(d, r[24]), x4);
      y4 = hn::MulAdd(hn::Set(d, r[25]), x5, y4);
      const auto y5 = hn::Mul(hn::Set(d, r[26]), x5);
      auto e = hn::Mul(y0, y0);
      e = hn::MulAdd(y1, y1, e);
      e = hn::MulAdd(y2, y2, e);
      e = hn::MulAdd(y3, y3, e);
      e = hn::MulAdd(y4, y4, e);
      e = hn::MulAdd(y5, y5, e);
      const auto w = Exp2NonPositive(d, hn::Mul(e, scale));
      auto vx = hn::MulAdd(hn::Set(d, r[30]), x0, hn::Set(d, r[27]));
      vx = hn::MulAdd(hn::Set(d, r[31]), x1, vx);
      vx = hn::MulAdd(hn::Set(d, r[32]), x2, vx);
      vx = hn::MulAdd(hn::Set(d, r[33]), x3, vx);
      vx = hn::MulAdd(hn::Set(d, r[34]), x4, vx);
      vx = hn::MulAdd(hn::Set(d, r[35]), x5, vx);
      auto vy = hn::MulAdd(hn::Set(d, r[36]), x0, hn::Set(d, r[28]));
      vy = hn::MulAdd(hn::Set(d, r[37]), x1, vy);
      vy = hn::MulAdd(hn::Set(d, r[38]), x2, vy);
      vy = hn::MulAdd(hn::Set(d, r[39]), x3, vy);
      vy = hn::MulAdd(hn::Set(d, r[40]), x4, vy);
      vy = hn::MulAdd(hn::Set(d, r[41]), x5, vy);
      auto vz = hn::MulAdd(hn::Set(d, r[42]), x0, hn::Set(d, r[29]));
      vz = hn::MulAdd(hn::Set(d, r[43]), x1, vz);
      vz = hn::MulAdd(hn::Set(d, r[44]), x2, vz);
      vz = hn::MulAdd(hn::Set(d, r[45]), x3, vz);
      vz = hn::MulAdd(hn::Set(d, r[46]), x4, vz);
      vz = hn::MulAdd(hn::Set(d, r[47]), x5, vz);
      sx = hn::MulAdd(w, vx, sx);
      sy = hn::MulAdd(w, vy, sy);
      sz = hn::MulAdd(w, vz, sz);
      sm = hn::MulAdd(w, hn::Set(d, r[48]), sm);
    }
    hn::StoreU(sx, d, sums + b);
    hn::StoreU(sy, d, sums + stride + b);
    hn::StoreU(sz, d, sums + 2 * stride + b);
    hn::StoreU(sm, d, sums + 3 * stride + b);
  }
}

// The same with the guide part of every record and target zero (the Gaussian iteration): only the
// spatial entries of the record are read.
void ClusterSums3(const float* targets, size_t stride, int n, const RecordRun* runs, int num_runs, float* sums) {
  const hn::ScalableTag<float> d;
  const int lanes = static_cast<int>(hn::Lanes(d));
  const auto scale = hn::Set(d, kNegHalfLog2e);
  for (int b = 0; b < n; b += lanes) {
    const auto t0 = hn::LoadU(d, targets + b), t1 = hn::LoadU(d, targets + stride + b),
               t2 = hn::LoadU(d, targets + 2 * stride + b);
    auto sx = hn::Zero(d), sy = hn::Zero(d), sz = hn::Zero(d), sm = hn::Zero(d);
    for (int q = 0; q < num_runs; ++q)
    for (const float *r = runs[q].first, *end = r + runs[q].count * kClusterRecord; r != end; r += kClusterRecord) {
      const auto x0 = hn::Sub(t0, hn::Set(d, r[0])), x1 = hn::Sub(t1, hn::Set(d, r[1])),
                 x2 = hn::Sub(t2, hn::Set(d, r[2]));
      auto y0 = hn::Mul(hn::Set(d, r[6]), x0);
      y0 = hn::MulAdd(hn::Set(d, r[7]), x1, y0);
      y0 = hn::MulAdd(hn::Set(d, r[8]), x2, y0);
      auto y1 = hn::Mul(hn::Set(d, r[12]), x1);
      y1 = hn::MulAdd(hn::Set(d, r[13]), x2, y1);
      const auto y2 = hn::Mul(hn::Set(d, r[17]), x2);
      auto e = hn::Mul(y0, y0);
      e = hn::MulAdd(y1, y1, e);
      e = hn::MulAdd(y2, y2, e);
      const auto w = Exp2NonPositive(d, hn::Mul(e, scale));
      auto vx = hn::MulAdd(hn::Set(d, r[30]), x0, hn::Set(d, r[27]));
      vx = hn::MulAdd(hn::Set(d, r[31]), x1, vx);
      vx = hn::MulAdd(hn::Set(d, r[32]), x2, vx);
      auto vy = hn::MulAdd(hn::Set(d, r[36]), x0, hn::Set(d, r[28]));
      vy = hn::MulAdd(hn::Set(d, r[37]), x1, vy);
      vy = hn::MulAdd(hn::Set(d, r[38]), x2, vy);
      auto vz = hn::MulAdd(hn::Set(d, r[42]), x0, hn::Set(d, r[29]));
      vz = hn::MulAdd(hn::Set(d, r[43]), x1, vz);
      vz = hn::MulAdd(hn::Set(d, r[44]), x2, vz);
      sx = hn::MulAdd(w, vx, sx);
      sy = hn::MulAdd(w, vy, sy);
      sz = hn::MulAdd(w, vz, sz);
      sm = hn::MulAdd(w, hn::Set(d, r[48]), sm);
    }
    hn::StoreU(sx, d, sums + b);
    hn::StoreU(sy, d, sums + stride + b);
    hn::StoreU(sz, d, sums + 2 * stride + b);
    hn::StoreU(sm, d, sums + 3 * stride + b);
  }
}

// Moments of one cluster (see cluster_moments): per lane float accumulators, masked tail.
void ClusterMoments(const PointArrays& s, const float* area, const std::int32_t* ranges, int num_ranges,
                    const float* mu, double* acc) {
  const hn::ScalableTag<float> d;
  const int lanes = static_cast<int>(hn::Lanes(d));
  const auto scale = hn::Set(d, kNegHalfLog2e);
  const float* col[6] = {s.px, s.py, s.pz, s.gx, s.gy, s.gz};
  const float* sig[3] = {s.vx, s.vy, s.vz};
  for (int q = 0; q < num_ranges; ++q) {
    const std::int32_t b = ranges[2 * q], e = ranges[2 * q + 1];
    hn::Vec<decltype(d)> a[kMomentCount];
    for (auto& v : a) v = hn::Zero(d);
    for (std::int32_t j = b; j < e; j += lanes) {
      const auto m = hn::FirstN(d, static_cast<size_t>(e - j));
      hn::Vec<decltype(d)> dl[6];
      auto d2 = hn::Zero(d);
      for (int k = 0; k < 6; ++k) {
        dl[k] = hn::IfThenElseZero(m, hn::Sub(hn::LoadU(d, col[k] + j), hn::Set(d, mu[k])));
        d2 = hn::MulAdd(dl[k], dl[k], d2);
      }
      const auto w = hn::IfThenElseZero(m, Exp2NonPositive(d, hn::Mul(d2, scale)));
      for (int c = 0; c < 3; ++c) {
        const auto vt = hn::Mul(w, hn::IfThenElseZero(m, hn::LoadU(d, sig[c] + j)));
        a[c] = hn::Add(a[c], vt);
        for (int k = 0; k < 6; ++k) a[3 + 6 * c + k] = hn::MulAdd(vt, dl[k], a[3 + 6 * c + k]);
      }
      const auto wa = hn::Mul(w, hn::IfThenElseZero(m, hn::LoadU(d, area + j)));
      int t = 21;
      for (int r = 0; r < 6; ++r) {
        const auto wr = hn::Mul(wa, dl[r]);
        for (int c = r; c < 6; ++c, ++t) a[t] = hn::MulAdd(wr, dl[c], a[t]);
      }
      a[42] = hn::Add(a[42], wa);
    }
    for (int k = 0; k < kMomentCount; ++k) acc[k] += hn::GetLane(hn::SumOfLanes(d, a[k]));
  }
}

}  // namespace rgnf::detail::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace rgnf::detail {
HWY_EXPORT(ExactSums);
HWY_EXPORT(ClusterSums);
HWY_EXPORT(ClusterSums3);
HWY_EXPORT(ClusterMoments);

void cluster_moments(const PointArrays& s, const float* area, const std::int32_t* ranges, int num_ranges,
                     const float* mu, double* acc) {
  HWY_DYNAMIC_DISPATCH(ClusterMoments)(s, area, ranges, num_ranges, mu, acc);
}

void cluster_sums(const float* targets, size_t stride, int n, const RecordRun* runs, int num_runs, float* sums,
                  bool use_guide) {
  if (use_guide) HWY_DYNAMIC_DISPATCH(ClusterSums)(targets, stride, n, runs, num_runs, sums);
  else HWY_DYNAMIC_DISPATCH(ClusterSums3)(targets, stride, n, runs, num_runs, sums);
}

void exact_sums(const PointArrays& targets, std::int32_t t_begin, std::int32_t t_end, const PointArrays& sources,
                const std::int32_t* ranges, int num_ranges, float r2, bool use_guide, double* out) {
  HWY_DYNAMIC_DISPATCH(ExactSums)(targets, t_begin, t_end, sources, ranges, num_ranges, r2, use_guide, out);
}
}  // namespace rgnf::detail
#endif
