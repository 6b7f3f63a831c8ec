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

template <bool kGuide>
void ExactSumsT(const PointArrays& t, std::int32_t t_begin, std::int32_t t_end, const PointArrays& s,
                const std::int32_t* ranges, int num_ranges, float r2, double* out) {
  const hn::ScalableTag<float> d;
  const size_t lanes = hn::Lanes(d);
  const auto vr2 = hn::Set(d, r2);
  const auto neg_half = hn::Set(d, -0.5f);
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
        const auto w = hn::IfThenElseZero(mask, hn::Exp(d, hn::Mul(e2, neg_half)));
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

}  // namespace rgnf::detail::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace rgnf::detail {
HWY_EXPORT(ExactSums);

void exact_sums(const PointArrays& targets, std::int32_t t_begin, std::int32_t t_end, const PointArrays& sources,
                const std::int32_t* ranges, int num_ranges, float r2, bool use_guide, double* out) {
  HWY_DYNAMIC_DISPATCH(ExactSums)(targets, t_begin, t_end, sources, ranges, num_ranges, r2, use_guide, out);
}
}  // namespace rgnf::detail
#endif
