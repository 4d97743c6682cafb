#include "robot_events.hpp"

#include <nlohmann/json.hpp>

namespace prog {

using nlohmann::json;

void RobotEventReporter::report(aura::action::RobotBackend& robot, std::uint64_t run, const std::string& skill,
                                std::int64_t now_ns) {
  for (const aura::action::BackendEvent& e : robot.take_events()) {
    json event = {{"type", "robot_" + e.type}, {"message", e.message}};
    if (e.type == "safety" && run != 0) {
      interrupted_run_ = run;
      event["run"] = run;
      event["skill"] = skill;
    }
    json patch = {{"events", json::array({event})}};
    if (e.type == "connection_lost") {
      unavailable_reason_ = e.message;
      patch["robot"] = {{"status", "unavailable"}};
      host_.error("prog: " + e.message + "; the robot is unavailable until it reconnects");
    } else if (e.type == "connected") {
      unavailable_reason_.clear();
      patch["robot"] = {{"status", "idle"}};
      host_.info("prog: " + e.message);
    } else if (e.type == "safety_cleared") {
      host_.info("prog: " + e.message);
    } else {
      host_.error("prog: " + e.message);
    }
    emit(patch.dump());
  }
  if (robot.state().available) {
    last_unavailable_ns_.reset();
    return;
  }
  if (last_unavailable_ns_ && now_ns < *last_unavailable_ns_ + 1'000'000'000) return;
  last_unavailable_ns_ = now_ns;
  emit(json{{"robot", {{"status", "unavailable"}}}}.dump());
}

void RobotEventReporter::emit(const std::string& patch) const {
  if (const aura_status s = host_.emit_evidence(patch); s != AURA_OK)
    host_.warn(std::string("prog: the host refused the evidence with ") + aura::sdk::status_name(s));
}

}  // namespace prog
