// Internal to aura_twin: the operator's body keypoints in 3D and the reaches of a twin
// script's "keypoints" option (aura/twin/script.hpp, KeypointsScript).
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "aura/twin/script.hpp"

namespace aura::twin {

// The "keypoints" object, already checked against the schema.
KeypointsScript parse_keypoints_script(const nlohmann::json& j);

class HumanKeypoints {
 public:
  HumanKeypoints(KeypointsScript script, HumanLook look);

  // The robot started `skill` at t: the reaches scripted for it are due from t + after_s.
  void robot_started(const std::string& skill, double t);
  // Moves a reaching hand in `hands` (the drawn, top-down arms) and returns the tick's
  // human_keypoints event.
  nlohmann::json tick(double t, std::array<Vec2, 2>& hands);

 private:
  struct Active {
    std::size_t reach = 0;  // index into script_.reaches
    double start = 0.0;  // when the hand leaves
    std::optional<std::array<double, 3>> from;  // where it left from (3D)
  };

  KeypointsScript script_;
  HumanLook look_;
  std::vector<Active> active_;
};

}  // namespace aura::twin
