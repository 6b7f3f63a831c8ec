// Exact backend: Eq. 1 summed over every face within kExactRadius·σs of each face. The faces are
// sorted into a uniform grid once (centroids do not move between iterations); each iteration sums
// over the grid rows that can reach the ball, in SIMD (float weights, double totals).

#include <algorithm>
#include <cmath>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "filter/backends.h"
#include "filter/point_set.h"

namespace rgnf::detail {
namespace {

class ExactBackend final : public FilterBackendImpl {
 public:
  explicit ExactBackend(const FilterInput& in)
      : in_(in),
        scaled_(ScaledPoints::scaled_positions(in)),
        grid_(scaled_, kExactRadius / 2.0),
        points_(in, scaled_, grid_.order()) {}

  void iterate(const RowMatrixX3d* guide, RowMatrixX3d& out, const std::function<void(double)>& progress) override {
    const bool use_guide = guide != nullptr && std::isfinite(in_.sigma_r);
    points_.set_guide(guide, in_.sigma_r);
    const PointArrays pa = points_.arrays();
    const Index ncells = grid_.num_cells();
    const float r2 = static_cast<float>(kExactRadius * kExactRadius);
    constexpr Index kChunks = 32;
    const Index chunk = std::max<Index>(1, (ncells + kChunks - 1) / kChunks);
    const auto& order = grid_.order();
    for (Index c0 = 0; c0 < ncells; c0 += chunk) {
      const Index c1 = std::min(ncells, c0 + chunk);
      tbb::parallel_for(tbb::blocked_range<Index>(c0, c1, 4), [&](const tbb::blocked_range<Index>& cells) {
        std::vector<CellRow> rows;
        std::vector<std::int32_t> ranges;
        std::vector<double> sums;
        for (Index c = cells.begin(); c < cells.end(); ++c) {
          neighbour_rows(grid_, grid_.cell_coords(c), kExactRadius, rows);
          ranges.clear();
          for (const CellRow& row : rows) {
            const auto [b, e] = grid_.row_range(row.z, row.y, row.x0, row.x1);
            if (e > b) { ranges.push_back(b); ranges.push_back(e); }
          }
          const std::int32_t tb = grid_.cell_begin(c), te = grid_.cell_begin(c + 1);
          sums.resize(3 * static_cast<size_t>(te - tb));
          exact_sums(pa, tb, te, pa, ranges.data(), static_cast<int>(ranges.size() / 2), r2, use_guide, sums.data());
          for (std::int32_t k = tb; k < te; ++k) {
            const double* s = &sums[3 * static_cast<size_t>(k - tb)];
            const double len = std::sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]);
            const auto f = order[k];
            // No weighted neighbour at all (isolated zero-area faces): keep the input normal.
            if (len > 0.0 && std::isfinite(len)) out.row(f) << s[0] / len, s[1] / len, s[2] / len;
            else out.row(f) = in_.N.row(f);
          }
        }
      });
      progress(static_cast<double>(c1) / static_cast<double>(ncells));
    }
  }

 private:
  FilterInput in_;
  RowMatrixX3d scaled_;
  SpatialGrid grid_;
  ScaledPoints points_;
};

}  // namespace

std::unique_ptr<FilterBackendImpl> make_exact_backend(const FilterInput& input) {
  return std::make_unique<ExactBackend>(input);
}

}  // namespace rgnf::detail
