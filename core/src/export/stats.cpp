#include "stats.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace aura::exporter {

nlohmann::json feature_stats(const std::vector<std::vector<double>>& rows) {
  const std::size_t width = rows.front().size();
  std::vector<double> lo(width, INFINITY), hi(width, -INFINITY), sum(width, 0.0), mean(width), std_dev(width);
  for (const auto& row : rows)
    for (std::size_t d = 0; d < width; ++d) {
      lo[d] = std::min(lo[d], row[d]);
      hi[d] = std::max(hi[d], row[d]);
      sum[d] += row[d];
    }
  const auto n = static_cast<double>(rows.size());
  for (std::size_t d = 0; d < width; ++d) mean[d] = sum[d] / n;
  std::vector<double> sq(width, 0.0);  // two passes: no cancellation for values far from zero
  for (const auto& row : rows)
    for (std::size_t d = 0; d < width; ++d) sq[d] += (row[d] - mean[d]) * (row[d] - mean[d]);
  for (std::size_t d = 0; d < width; ++d) std_dev[d] = std::sqrt(sq[d] / n);
  return {{"min", lo}, {"max", hi}, {"mean", mean}, {"std", std_dev},
          {"count", std::vector<std::int64_t>{static_cast<std::int64_t>(rows.size())}}};
}

}  // namespace aura::exporter
