// The gesture monitor plugin: hand landmarks from the episode's events (type
// "hand_landmarks" by default) or from a pose service over HTTP (auraplug/pose/pose_monitor.hpp),
// classified and turned into gesture events and a latched safety stop
// (auraplug/gesture/gesture_monitor.hpp). An unreachable service is logged and reported in
// extensions.gesture.
#include "auraplug/gesture/gesture_monitor.hpp"
#include "auraplug/pose/pose_monitor.hpp"

namespace aura::gesture {

class GesturePlugin final : public pose::PoseMonitor<GestureMonitor, Config> {
 public:
  static constexpr const char* kName = "gesture";
  static constexpr const char* kVersion = "1.0.0";
  static constexpr const char* kDescription =
      "Hand gestures (Open_Palm, Pointing_Up, Thumb_Up, Victory) from hand landmarks: gesture events and a safety stop";
  static constexpr const char* kConfigSchema = aura::gesture::kConfigSchema;

  GesturePlugin(sdk::Host host, std::string_view config_json)
      : PoseMonitor(host, config_json, kName, parse_config, {"hands"}) {}

 private:
  std::optional<nlohmann::json> idle(double) override { return std::nullopt; }

  std::optional<nlohmann::json> unavailable(const std::string& reason, double) override {
    auto patch = logic().unavailable(reason);
    if (patch) host().warn("gesture: pose service unavailable: " + reason);
    return patch;
  }

  void log(const nlohmann::json& patch) const override {
    for (const auto& e : patch.value("events", nlohmann::json::array())) host().info("gesture: " + e.dump());
  }
};

}  // namespace aura::gesture

AURA_PLUGIN(aura::gesture::GesturePlugin)
