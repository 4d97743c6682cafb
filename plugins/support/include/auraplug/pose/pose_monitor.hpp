// auraplug/pose/pose_monitor.hpp -- the plugin shell of a monitor fed by pose messages
// (the gesture and activity monitors).
//
// The shell parses the config and the task (auraplug/support/json.hpp) into the logic's
// Config, then feeds the logic pose messages from one of two sources:
//   "events"  source events of type config.event_type, parsed by parse_pose_message; a bad
//             message is logged ("<name>: dropped a message: ...") and dropped;
//   "http"    one pose service request per BGR8 frame (auraplug/pose/http_pose_client.hpp)
//             asking for `want`; a failed request goes to unavailable().
// Every frame without a service request goes to idle(). Each patch the logic returns is
// logged by log() and emitted as evidence.
//
// Logic needs: explicit Logic(Config), const Config& config() with a pose::PoseInput
// `input` (auraplug/pose/pose_input.hpp), and std::optional<nlohmann::json> observe(const PoseMessage&, double t).
#pragma once

#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <aura/plugin.hpp>
#include <nlohmann/json.hpp>

#include "aura/json/parse.hpp"
#include "auraplug/pose/http_pose_client.hpp"
#include "auraplug/pose/pose_input.hpp"
#include "auraplug/pose/pose_message.hpp"
#include "auraplug/support/json.hpp"

namespace aura::pose {

template <class Logic, class Config>
class PoseMonitor : public sdk::Monitor {
 public:
  // `parse` is the logic's parse_config(config, task); its std::invalid_argument becomes
  // sdk::Error(AURA_INVALID_ARGUMENT).
  using ParseConfig = Config (*)(const nlohmann::json& config, const nlohmann::json& task);

  PoseMonitor(sdk::Host host, std::string_view config_json, std::string name, ParseConfig parse,
              std::vector<std::string> want)
      : Monitor(host), name_(std::move(name)), want_(std::move(want)), logic_(load(host, config_json, parse)) {
    if (logic_.config().input.source == "http") client_ = std::make_unique<HttpPoseClient>(logic_.config().input.http);
  }

  void on_frame(const sdk::Frame& frame) final {
    const double t = seconds();
    if (!client_) {
      emit(idle(t));
      return;
    }
    if (frame.pixel_format != AURA_PIXEL_BGR8) return;
    try {
      const ImageView image{frame.data, static_cast<int>(frame.width), static_cast<int>(frame.height), frame.stride};
      emit(logic_.observe(client_->request(image, want_), t));
    } catch (const PoseServiceError& e) {
      emit(unavailable(e.what(), t));
    }
  }

  void on_event(std::string_view event_json) final {
    if (client_) return;
    std::vector<Diagnostic> ignored;  // the host sends JSON it rendered itself
    const std::optional<nlohmann::json> parsed = json::parse_text(event_json, "event", ignored);
    if (!parsed) return;
    const nlohmann::json& event = *parsed;
    if (!event.is_object() || event.value("type", std::string()) != logic_.config().input.event_type) return;
    try {
      emit(logic_.observe(parse_pose_message(event, logic_.config().input.event_type + " event"), seconds()));
    } catch (const PoseMessageError& e) {
      host().warn(name_ + ": dropped a message: " + e.what());
    }
  }

 protected:
  Logic& logic() { return logic_; }

 private:
  // A frame while the source is events (nothing to ask a service).
  virtual std::optional<nlohmann::json> idle(double t) = 0;
  // The pose service failed with `reason`.
  virtual std::optional<nlohmann::json> unavailable(const std::string& reason, double t) = 0;
  // Logs a patch before it is emitted.
  virtual void log(const nlohmann::json& patch) const = 0;

  Config load(const sdk::Host& host, std::string_view config_json, ParseConfig parse) const {
    const nlohmann::json config = support::parse_or_throw(config_json, name_, "config");
    const nlohmann::json task = support::parse_or_throw(host.read_task(), name_, "the task");
    try {
      return parse(config, task);
    } catch (const std::invalid_argument& e) {
      throw sdk::Error(AURA_INVALID_ARGUMENT, e.what());
    }
  }

  double seconds() const { return static_cast<double>(host().now_ns()) / 1e9; }

  void emit(const std::optional<nlohmann::json>& patch) const {
    if (!patch) return;
    log(*patch);
    if (host().emit_evidence(patch->dump()) != AURA_OK) host().warn(name_ + ": the host refused the evidence");
  }

  std::string name_;
  std::vector<std::string> want_;
  Logic logic_;
  std::unique_ptr<HttpPoseClient> client_;
};

}  // namespace aura::pose
