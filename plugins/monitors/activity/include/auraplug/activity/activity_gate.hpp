// auraplug/activity/activity_gate.hpp -- the body-activity gate, without the plugin.
//
// Each pose message with bodies is one observation. The displacement is the mean distance
// (px) that the keypoints of the first body moved since the previous observation, over the
// keypoints seen (score >= min_keypoint_score) in both. The gate is *active* while the
// displacement exceeds `threshold_px`, and for `hold_s` after it last did; a person who
// stands still (or is not in view) closes it.
//
// When the pose source is unavailable (the service fails, or no keypoints arrived for
// `stale_after_s`, or none yet) the gate falls back to always-on and says so. Evidence:
//   extensions.activity = {"active": bool, "displacement_px": number (null, i.e. removed, when
//                          there is none),
//                          "fallback": bool, "reason": "..."|null, "source": "events"|"http"}
//   and, when `state_variable` is set (a boolean of the state schema), state.<var> = active.
// A patch is returned only when `active` or `fallback` changes.
#pragma once

#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "auraplug/pose/pose_input.hpp"
#include "auraplug/pose/pose_message.hpp"

namespace aura::activity {

struct Config {
  pose::PoseInput input{"events", "body_keypoints", {}};  // "source", "event_type", "http"
  double threshold_px = 4.0;
  double min_keypoint_score = 0.3;
  double hold_s = 1.0;
  double stale_after_s = 2.0;
  std::string state_variable;  // "" = none
};

inline constexpr const char* kConfigSchema = R"({
  "type": "object",
  "additionalProperties": false,
  "properties": {
    )" AURAPLUG_POSE_INPUT_PROPERTIES R"(,
    "threshold_px": {"type": "number", "minimum": 0},
    "min_keypoint_score": {"type": "number", "minimum": 0, "maximum": 1},
    "hold_s": {"type": "number", "minimum": 0},
    "stale_after_s": {"type": "number", "exclusiveMinimum": 0},
    "state_variable": {"type": "string"}
  }
})";

// `config` as validated by kConfigSchema; `task` is host->read_task()'s JSON. Throws
// std::invalid_argument.
Config parse_config(const nlohmann::json& config, const nlohmann::json& task);

// Mean displacement of the keypoints seen in both, or nullopt when none are.
std::optional<double> mean_displacement(const pose::Body& before, const pose::Body& after, double min_score);

class ActivityGate {
 public:
  explicit ActivityGate(Config config);

  // One observation at t (seconds); the patch when the gate changed.
  std::optional<nlohmann::json> observe(const pose::PoseMessage& message, double t);
  // Called every frame: falls back when no observation arrived for stale_after_s.
  std::optional<nlohmann::json> tick(double t);
  // The source failed: falls back with the reason.
  std::optional<nlohmann::json> unavailable(const std::string& reason, double t);

  bool active() const { return active_; }
  bool fallback() const { return fallback_; }
  const Config& config() const { return config_; }

 private:
  std::optional<nlohmann::json> set(bool active, bool fallback, std::optional<double> displacement,
                                    const std::string& reason);

  Config config_;
  std::optional<pose::Body> previous_;
  std::optional<double> last_seen_t_;
  std::optional<double> last_motion_t_;
  bool active_ = true;
  bool fallback_ = true;
  bool reported_ = false;
};

}  // namespace aura::activity
