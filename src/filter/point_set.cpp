#include "filter/point_set.h"

#include <cmath>

namespace rgnf::detail {

RowMatrixX3d ScaledPoints::scaled_positions(const FilterInput& in) {
  const Eigen::RowVector3d centre = 0.5 * (in.C.colwise().minCoeff() + in.C.colwise().maxCoeff());
  return (in.C.rowwise() - centre) / in.sigma_s;
}

ScaledPoints::ScaledPoints(const FilterInput& in, const RowMatrixX3d& scaled, const std::vector<std::int32_t>& order)
    : n_(in.C.rows()), order_(order), stride_(static_cast<size_t>(n_) + kKernelPadding) {
  data_.assign(9 * stride_, 0.0f);
  // Padding slots hold far-away positions so a stray unmasked read could never add weight.
  for (int b = 0; b < 3; ++b)
    for (size_t k = static_cast<size_t>(n_); k < stride_; ++k) data_[b * stride_ + k] = 1e30f;
  const double mean_area = in.A.mean() > 0 ? in.A.mean() : 1.0;
  for (Index i = 0; i < n_; ++i) {
    const auto f = order_[i];
    for (int c = 0; c < 3; ++c) {
      data_[c * stride_ + i] = static_cast<float>(scaled(f, c));
      data_[(6 + c) * stride_ + i] = static_cast<float>(in.N(f, c) * (in.A(f) / mean_area));
    }
  }
}

void ScaledPoints::set_guide(const RowMatrixX3d* guide, double sigma_r) {
  const bool zero = guide == nullptr || !std::isfinite(sigma_r);
  for (Index i = 0; i < n_; ++i) {
    const auto f = order_[i];
    for (int c = 0; c < 3; ++c)
      data_[(3 + c) * stride_ + i] = zero ? 0.0f : static_cast<float>((*guide)(f, c) / sigma_r);
  }
}

PointArrays ScaledPoints::arrays() const {
  const float* p = data_.data();
  return {p, p + stride_, p + 2 * stride_, p + 3 * stride_, p + 4 * stride_,
          p + 5 * stride_, p + 6 * stride_, p + 7 * stride_, p + 8 * stride_};
}

}  // namespace rgnf::detail
