#include "filter/spatial_grid.h"

#include <algorithm>
#include <cmath>

#include <tbb/parallel_sort.h>

namespace rgnf::detail {

SpatialGrid::SpatialGrid(const RowMatrixX3d& P, double cell) {
  const Index n = P.rows();
  origin_ = n ? Eigen::RowVector3d(P.colwise().minCoeff()) : Eigen::RowVector3d::Zero();
  const Eigen::RowVector3d hi = n ? Eigen::RowVector3d(P.colwise().maxCoeff()) : Eigen::RowVector3d::Zero();
  cell_ = std::max(cell, (hi - origin_).maxCoeff() * 0x1.0p-20);
  if (!(cell_ > 0.0)) cell_ = 1.0;
  for (int d = 0; d < 3; ++d) dims_[d] = static_cast<std::int64_t>(std::floor((hi(d) - origin_(d)) / cell_)) + 1;

  // Sort (key, index) pairs: the pairs are distinct, so the result is the same on every run and for
  // any thread count.
  std::vector<std::pair<std::int64_t, std::int32_t>> k(static_cast<size_t>(n));
  for (Index i = 0; i < n; ++i) {
    const auto c = coords_of(P.row(i));
    k[i] = {key(c[0], c[1], c[2]), static_cast<std::int32_t>(i)};
  }
  tbb::parallel_sort(k.begin(), k.end());
  order_.resize(static_cast<size_t>(n));
  for (Index i = 0; i < n; ++i) order_[i] = k[i].second;
  for (Index i = 0; i < n; ++i) {
    const std::int64_t ki = k[i].first;
    if (keys_.empty() || keys_.back() != ki) {
      keys_.push_back(ki);
      starts_.push_back(static_cast<std::int32_t>(i));
    }
  }
  starts_.push_back(static_cast<std::int32_t>(n));
  const std::int64_t rows = dims_[1] * dims_[2];
  if (rows <= 4 * static_cast<std::int64_t>(keys_.size()) + 4096) {
    row_first_.assign(static_cast<size_t>(rows) + 1, static_cast<std::int32_t>(keys_.size()));
    for (size_t c = keys_.size(); c-- > 0;) row_first_[keys_[c] / dims_[0]] = static_cast<std::int32_t>(c);
    for (std::int64_t r = rows; r-- > 0;) row_first_[r] = std::min(row_first_[r], row_first_[r + 1]);
  }
  coords_.resize(keys_.size());
  for (size_t c = 0; c < keys_.size(); ++c) {
    const std::int64_t k = keys_[c];
    coords_[c] = {k % dims_[0], (k / dims_[0]) % dims_[1], k / (dims_[0] * dims_[1])};
  }
}

std::array<std::int64_t, 3> SpatialGrid::coords_of(const Eigen::RowVector3d& p) const {
  std::array<std::int64_t, 3> c;
  for (int d = 0; d < 3; ++d)
    c[d] = std::clamp<std::int64_t>(static_cast<std::int64_t>(std::floor((p(d) - origin_(d)) / cell_)), 0, dims_[d] - 1);
  return c;
}

std::pair<Index, Index> SpatialGrid::cell_range(std::int64_t z, std::int64_t y, std::int64_t x0, std::int64_t x1) const {
  if (z < 0 || z >= dims_[2] || y < 0 || y >= dims_[1]) return {0, 0};
  x0 = std::max<std::int64_t>(x0, 0);
  x1 = std::min<std::int64_t>(x1, dims_[0] - 1);
  if (x0 > x1) return {0, 0};
  auto lo = keys_.begin(), hi = keys_.end();
  if (!row_first_.empty()) {
    const std::int64_t r = z * dims_[1] + y;
    lo = keys_.begin() + row_first_[r];
    hi = keys_.begin() + row_first_[r + 1];
  }
  const auto b = std::lower_bound(lo, hi, key(x0, y, z));
  const auto e = std::upper_bound(b, hi, key(x1, y, z));
  return {b - keys_.begin(), e - keys_.begin()};
}

std::pair<std::int32_t, std::int32_t> SpatialGrid::row_range(std::int64_t z, std::int64_t y, std::int64_t x0,
                                                             std::int64_t x1) const {
  const auto [b, e] = cell_range(z, y, x0, x1);
  return {starts_[b], starts_[e]};
}

void neighbour_rows(const SpatialGrid& grid, const std::array<std::int64_t, 3>& t, double radius,
                    std::vector<CellRow>& rows) {
  rows.clear();
  // Gap between the target cell and a cell `d` cells away along one axis: (|d| - 1)·cell for |d| >= 1.
  const auto m = static_cast<std::int64_t>(std::ceil(radius / grid.cell()));
  auto gap = [&](std::int64_t d) {
    const double g = (std::abs(d) - 1) * grid.cell();
    return d == 0 || g < 0 ? 0.0 : g;
  };
  const double r2 = radius * radius;
  for (std::int64_t dz = -m; dz <= m; ++dz) {
    for (std::int64_t dy = -m; dy <= m; ++dy) {
      const double rest = r2 - gap(dz) * gap(dz) - gap(dy) * gap(dy);
      if (rest < 0) continue;
      // Largest |dx| with gap(dx)^2 <= rest.
      const auto mx = std::min<std::int64_t>(m, static_cast<std::int64_t>(std::floor(std::sqrt(rest) / grid.cell())) + 1);
      rows.push_back({t[2] + dz, t[1] + dy, t[0] - mx, t[0] + mx});
    }
  }
}

}  // namespace rgnf::detail
