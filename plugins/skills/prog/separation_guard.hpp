// Speed and separation monitoring in the prog executor (docs/robot.md, "Speed and
// separation monitoring"): the config's "separation" block, the human keypoints read from
// the world model, and the command of aura/action/separation.hpp every control period.
//
// Keypoints: the world field named by "keypoints" (a dotted path, e.g.
// "extensions.human_keypoints") holds the newest message
//   {"t": seconds, "frame": "robot_base", "names": [...], "points": [[x, y, z], ...]}
// at most 33 points, metres in the robot base frame, one name per point. A message that is
// absent, malformed or in another frame counts as unobserved (when_unobserved decides) and
// its problem is reported once per distinct text through `problem()`.
// Not thread-safe: the executor calls it under its lock.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "aura/action/robot_backend.hpp"
#include "aura/action/separation.hpp"

namespace prog {

struct SeparationConfig {
  aura::action::SeparationParams params;
  std::string keypoints;  // the world path, as written
};

// The block, after the schema (config.hpp, definitions/separation) accepted it. Throws
// aura::sdk::Error naming the field for what the schema cannot say.
SeparationConfig read_separation(const nlohmann::json& block);

class SeparationGuard {
 public:
  explicit SeparationGuard(SeparationConfig config);

  // Takes the keypoints from the world snapshot text (re-parsed only when the text changed).
  void observe_world(const std::string& world_text);
  // The command at host time t for the arm's state; the event to emit when it changed.
  std::optional<nlohmann::json> evaluate(double t, const aura::action::RobotState& robot);
  const aura::action::SeparationCommand& command() const { return monitor_.last(); }
  // The current command as the world's extensions.separation (and an event's fields).
  nlohmann::json describe() const;
  bool latched() const { return monitor_.latched(); }
  bool clear() { return monitor_.clear(); }
  // A new problem with the keypoints message since the last call ("" none).
  std::string take_problem();
  const SeparationConfig& config() const { return config_; }

 private:
  void read_message(const nlohmann::json& world);

  SeparationConfig config_;
  std::vector<std::string> path_;
  aura::action::SeparationMonitor monitor_;
  std::string world_text_;
  std::vector<Eigen::Vector3d> points_;
  std::vector<std::string> names_;
  std::optional<double> seen_t_;
  std::string problem_, reported_problem_;
  std::string previous_mode_ = "full_speed";  // the mode before the last change
};

}  // namespace prog
