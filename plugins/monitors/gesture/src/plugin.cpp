// The gesture monitor plugin: hand landmarks from the episode's events (type
// "hand_landmarks" by default) or from a pose service over HTTP (one request per frame it
// is given), classified and turned into gesture events and a latched safety stop
// (aura/gesture/gesture_monitor.hpp). A bad message is logged with its JSON pointer and
// dropped; an unreachable service is logged and reported in extensions.gesture.
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <aura/plugin.hpp>
#include <nlohmann/json.hpp>

#include "aura/gesture/gesture_monitor.hpp"
#include "aura/json/parse.hpp"

namespace aura::gesture {
namespace {

nlohmann::json parse_or_throw(std::string_view text, const char* what) {
  try {
    return json::parse_text_or_throw(text, what);
  } catch (const std::exception& e) {
    throw sdk::Error(AURA_INVALID_ARGUMENT, std::string("gesture: ") + e.what());
  }
}

}  // namespace

class GesturePlugin final : public sdk::Monitor {
 public:
  static constexpr const char* kName = "gesture";
  static constexpr const char* kVersion = "1.0.0";
  static constexpr const char* kDescription =
      "Hand gestures (Open_Palm, Pointing_Up, Thumb_Up, Victory) from hand landmarks: gesture events and a safety stop";
  static constexpr const char* kConfigSchema = aura::gesture::kConfigSchema;

  GesturePlugin(sdk::Host host, std::string_view config_json) : Monitor(host), monitor_(load(host, config_json)) {
    if (monitor_.config().source == "http") client_ = std::make_unique<pose::HttpPoseClient>(monitor_.config().http);
  }

  void on_frame(const sdk::Frame& frame) override {
    if (!client_ || frame.pixel_format != AURA_PIXEL_BGR8) return;
    const double t = seconds();
    try {
      const pose::ImageView image{frame.data, static_cast<int>(frame.width), static_cast<int>(frame.height), frame.stride};
      emit(monitor_.observe(client_->request(image, {"hands"}), t));
    } catch (const pose::PoseServiceError& e) {
      auto patch = monitor_.unavailable(e.what());
      if (patch) host().warn(std::string("gesture: pose service unavailable: ") + e.what());
      emit(patch);
    }
  }

  void on_event(std::string_view event_json) override {
    if (monitor_.config().source != "events") return;
    std::vector<Diagnostic> ignored;  // the host sends JSON it rendered itself
    const auto parsed = json::parse_text(event_json, "event", ignored);
    if (!parsed) return;
    const nlohmann::json& event = *parsed;
    if (!event.is_object() || event.value("type", std::string()) != monitor_.config().event_type) return;
    try {
      emit(monitor_.observe(pose::parse_pose_message(event, monitor_.config().event_type + " event"), seconds()));
    } catch (const pose::PoseMessageError& e) {
      host().warn(std::string("gesture: dropped a message: ") + e.what());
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
    if (patch->contains("events"))
      for (const auto& e : (*patch)["events"]) host().info("gesture: " + e.dump());
    sdk::check(host().emit_evidence(patch->dump()), "gesture: emit_evidence");
  }

  GestureMonitor monitor_;
  std::unique_ptr<pose::HttpPoseClient> client_;
};

}  // namespace aura::gesture

AURA_PLUGIN(aura::gesture::GesturePlugin)
