// The activity monitor plugin: body keypoints from the episode's events (type
// "body_keypoints" by default) or from a pose service over HTTP (auraplug/pose/pose_monitor.hpp)
// drive the activity gate (auraplug/activity/activity_gate.hpp). While the source is
// unavailable the gate is always on, logged once per outage and marked in the evidence.
#include "auraplug/activity/activity_gate.hpp"
#include "auraplug/pose/pose_monitor.hpp"

namespace aura::activity {

class ActivityPlugin final : public pose::PoseMonitor<ActivityGate, Config> {
 public:
  static constexpr const char* kName = "activity";
  static constexpr const char* kVersion = "1.0.0";
  static constexpr const char* kDescription =
      "Body keypoints to an activity gate (mean keypoint displacement); always on while the pose source is unavailable";
  static constexpr const char* kConfigSchema = aura::activity::kConfigSchema;

  ActivityPlugin(sdk::Host host, std::string_view config_json)
      : PoseMonitor(host, config_json, kName, parse_config, {"bodies"}) {}

 private:
  std::optional<nlohmann::json> idle(double t) override { return logic().tick(t); }

  std::optional<nlohmann::json> unavailable(const std::string& reason, double t) override {
    return logic().unavailable(reason, t);
  }

  void log(const nlohmann::json& patch) const override {
    const auto& a = patch["extensions"]["activity"];
    if (a.value("fallback", false)) host().warn("activity: " + a.value("reason", std::string("fallback")));
    else host().info(std::string("activity: gate ") + (a.value("active", false) ? "active" : "idle"));
  }
};

}  // namespace aura::activity

AURA_PLUGIN(aura::activity::ActivityPlugin)
