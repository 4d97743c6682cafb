// auraplug/gesture/gesture_monitor.hpp -- the gesture monitor's logic, without the plugin.
//
// Each pose message with hands is one observation: every hand of at least `min_hand_score`
// is classified, the highest-ranked class is the frame's class, the hysteresis makes it
// stable. When the stable class changes, `observe` returns one evidence patch:
//   events      {"type": "gesture", "gesture": G, "hand": "Right", "score": s} when G != none
//               (what reactive rules `"on": "gesture"` match), plus
//               {"type": "safety_stop", "gesture": G} on a stop gesture while not stopped and
//               {"type": "safety_resume", "gesture": G} on a resume gesture while stopped
//               (what `"on": "event"` rules match);
//   state       {<stop_variable>: true|false} on stop/resume when `stop_variable` is set (a
//               boolean of the state schema, so safety rules can hold the robot while stopped);
//   extensions  {"gesture": {"class": G, "stopped": bool, "since": t, "source": ...}}.
// Open_Palm and Pointing_Up stop; Thumb_Up and Victory resume.
#pragma once

#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "auraplug/gesture/classifier.hpp"
#include "auraplug/pose/pose_input.hpp"
#include "auraplug/pose/pose_message.hpp"

namespace aura::gesture {

struct Config {
  pose::PoseInput input{"events", "hand_landmarks", {}};  // "source", "event_type", "http"
  int enter_frames = 3;
  int exit_frames = 5;
  double min_hand_score = 0.5;
  std::string stop_variable;  // "" = none
  ClassifierConfig classifier;
};

inline constexpr const char* kConfigSchema = R"({
  "type": "object",
  "additionalProperties": false,
  "properties": {
    )" AURAPLUG_POSE_INPUT_PROPERTIES R"(,
    "enter_frames": {"type": "integer", "minimum": 1},
    "exit_frames": {"type": "integer", "minimum": 1},
    "min_hand_score": {"type": "number", "minimum": 0, "maximum": 1},
    "stop_variable": {"type": "string"},
    "classifier": {
      "type": "object", "additionalProperties": false,
      "properties": {
        "extended_max_bend_deg": {"type": "number", "exclusiveMinimum": 0, "maximum": 180},
        "folded_min_bend_deg": {"type": "number", "exclusiveMinimum": 0, "maximum": 360},
        "thumb_out_ratio": {"type": "number", "minimum": 0},
        "up_max_angle_deg": {"type": "number", "exclusiveMinimum": 0, "maximum": 180}
      }
    }
  }
})";

// `config` as validated by kConfigSchema; `task` is host->read_task()'s JSON (the stop
// variable must be a boolean of its state schema). Throws std::invalid_argument.
Config parse_config(const nlohmann::json& config, const nlohmann::json& task);

class GestureMonitor {
 public:
  explicit GestureMonitor(Config config);

  // One observation at time t (seconds); the patch when the stable class changed.
  std::optional<nlohmann::json> observe(const pose::PoseMessage& message, double t);

  // The patch that reports the pose source unavailable (once per outage; nullopt after).
  std::optional<nlohmann::json> unavailable(const std::string& reason);

  Gesture stable() const { return hysteresis_.stable(); }
  bool stopped() const { return stopped_; }
  const Config& config() const { return config_; }

 private:
  nlohmann::json extension() const;

  Config config_;
  Hysteresis hysteresis_;
  bool stopped_ = false;
  bool outage_reported_ = false;
  double since_ = 0.0;
};

}  // namespace aura::gesture
