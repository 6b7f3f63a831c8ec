#pragma once
// The filter's points in scaled float form (position / σs about the centre of the bounding box,
// guide / σr, signal A·n / Ā), in the sorted order of a SpatialGrid. Shared by the backends.

#include <vector>

#include "filter/backends.h"
#include "filter/kernels.h"
#include "filter/spatial_grid.h"

namespace rgnf::detail {

class ScaledPoints {
 public:
  /// Scaled positions (double, #F by 3) of the input: (C - centre) / σs.
  static RowMatrixX3d scaled_positions(const FilterInput& in);

  /// Fills positions and signal in the grid's sorted order.
  ScaledPoints(const FilterInput& in, const RowMatrixX3d& scaled, const std::vector<std::int32_t>& order);

  /// Loads guide / σr in sorted order (zero when guide is null or σr is infinite).
  void set_guide(const RowMatrixX3d* guide, double sigma_r);
  PointArrays arrays() const;
  Index size() const { return n_; }

 private:
  Index n_;
  const std::vector<std::int32_t>& order_;
  std::vector<float> data_;  // 9 blocks of n_ + padding floats: px py pz gx gy gz vx vy vz
  size_t stride_;
};

}  // namespace rgnf::detail
