// The activity monitor plugin: body keypoints from the episode's events (type
// "body_keypoints" by default) or from a pose service over HTTP (one request per frame it
// is given) drive the activity gate (aura/activity/activity_gate.hpp). While the source is
// unavailable the gate is always on, logged once per outage and marked in the evidence.
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <aura/plugin.hpp>
#include <nlohmann/json.hpp>

#include "aura/activity/activity_gate.hpp"
#include "aura/json/parse.hpp"

namespace aura::activity {
namespace {

nlohmann::json parse_or_throw(std::string_view text, const char* what) {
  try {
    return json::parse_text_or_throw(text, what);
  } catch (const std::exception& e) {
    throw sdk::Error(AURA_INVALID_ARGUMENT, std::string("activity: ") + e.what());
  }
}

}  // namespace

class ActivityPlugin final : public sdk::Monitor {
 public:
  static constexpr const char* kName = "activity";
  static constexpr const char* kVersion = "1.0.0";
  static constexpr const char* kDescription =
      "Body keypoints to an activity gate (mean keypoint displacement); always on while the pose source is unavailable";
  static constexpr const char* kConfigSchema = aura::activity::kConfigSchema;

  ActivityPlugin(sdk::Host host, std::string_view config_json) : Monitor(host), gate_(load(host, config_json)) {
    if (gate_.config().source == "http") client_ = std::make_unique<pose::HttpPoseClient>(gate_.config().http);
  }

  void on_frame(const sdk::Frame& frame) override {
    const double t = seconds();
    if (!client_) {
      emit(gate_.tick(t));
      return;
    }
    if (frame.pixel_format != AURA_PIXEL_BGR8) return;
    try {
      const pose::ImageView image{frame.data, static_cast<int>(frame.width), static_cast<int>(frame.height), frame.stride};
      emit(gate_.observe(client_->request(image, {"bodies"}), t));
    } catch (const pose::PoseServiceError& e) {
      emit(gate_.unavailable(e.what(), t));
    }
  }

  void on_event(std::string_view event_json) override {
    if (client_) return;
    std::vector<Diagnostic> ignored;  // the host sends JSON it rendered itself
    const auto parsed = json::parse_text(event_json, "event", ignored);
    if (!parsed) return;
    const nlohmann::json& event = *parsed;
    if (!event.is_object() || event.value("type", std::string()) != gate_.config().event_type) return;
    try {
      emit(gate_.observe(pose::parse_pose_message(event, gate_.config().event_type + " event"), seconds()));
    } catch (const pose::PoseMessageError& e) {
      host().warn(std::string("activity: dropped a message: ") + e.what());
    }
  }

 private:
  static Config load(const sdk::Host& host, std::string_view config_json) {
    try {
      return parse_config(parse_or_throw(config_json, "config"), parse_or_throw(host.read_task(), "the task"));
    } catch (const std::invalid_argument& e) {
      throw sdk::Error(AURA_INVALID_ARGUMENT, e.what());
    }
  }

  double seconds() const { return static_cast<double>(host().now_ns()) / 1e9; }

  void emit(const std::optional<nlohmann::json>& patch) const {
    if (!patch) return;
    const auto& a = (*patch)["extensions"]["activity"];
    if (a.value("fallback", false)) host().warn("activity: " + a.value("reason", std::string("fallback")));
    else host().info(std::string("activity: gate ") + (a.value("active", false) ? "active" : "idle"));
    sdk::check(host().emit_evidence(patch->dump()), "activity: emit_evidence");
  }

  ActivityGate gate_;
  std::unique_ptr<pose::HttpPoseClient> client_;
};

}  // namespace aura::activity

AURA_PLUGIN(aura::activity::ActivityPlugin)
