// Internal to aura_export: LeRobot's per-feature statistics (meta/stats.json and the
// episodes' stats/<feature>/<stat> columns): min, max, mean, std (population, ddof 0) and
// count, each per dimension, over the rows given.
#pragma once

#include <vector>

#include <nlohmann/json.hpp>

namespace aura::exporter {

// rows: one vector of the feature's dimensions a frame (all of one width, at least one row).
nlohmann::json feature_stats(const std::vector<std::vector<double>>& rows);

}  // namespace aura::exporter
