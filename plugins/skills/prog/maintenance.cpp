#include "maintenance.hpp"

#include <aura/plugin.hpp>

namespace prog {

using nlohmann::json;
namespace act = aura::action;

json ur_robot_state(const act::UrBackend& ur, bool available) {
  const act::UrSample sample = ur.last_sample();
  return {{"safety_mode", act::ur_safety_mode_name(sample.safety_mode)},
          {"robot_mode", act::ur_robot_mode_name(sample.robot_mode)},
          {"message", available ? "the controller is connected" : "the controller is not connected"}};
}

json ur_clear_protective_stop(act::UrBackend& ur) {
  act::UrRecovery recovery;
  try {
    recovery = ur.clear_protective_stop();
  } catch (const act::UrRecoveryRefused& e) {
    std::string why = std::string("prog: ") + e.what();
    for (std::size_t i = 0; i < e.done().size(); ++i) why += (i ? "; " : " (done: ") + e.done()[i];
    if (!e.done().empty()) why += ")";
    throw aura::sdk::Error(e.retry_later() ? AURA_BUSY : AURA_ERROR, why);
  }
  const std::string modes = "the controller reports safety mode " + recovery.safety_mode + " and robot mode " +
                            recovery.robot_mode;
  return {{"cleared", recovery.cleared},
          {"done", recovery.done},
          {"safety_mode", recovery.safety_mode},
          {"robot_mode", recovery.robot_mode},
          {"message", (recovery.cleared ? "cleared: " : "nothing to clear: ") + modes}};
}

json maintain_robot(const std::string& action, act::UrBackend* ur, bool available, SeparationGuard* guard,
                    std::uint64_t interrupted_run, const std::string& running, const aura::sdk::Host& host) {
  json answer = {{"action", action}, {"backend", ur ? "ur" : "sim"}, {"cleared", false}, {"done", json::array()},
                 {"interrupted_run", interrupted_run ? json(interrupted_run) : json(nullptr)}};
  if (guard && action == "clear_protective_stop" && guard->latched()) {
    if (!guard->clear())
      throw aura::sdk::Error(AURA_BUSY, "prog: the separation stop cannot be cleared: " + guard->describe().dump());
    answer["cleared"] = true;
    answer["done"].push_back("separation stop cleared");
    host.info("prog: the separation protective stop was cleared by an operator");
  }
  if (!ur) {
    answer.update({{"safety_mode", "NORMAL"}, {"robot_mode", "RUNNING"},
                   {"message", "nothing to clear: the simulated twin has no protective or emergency stop"}});
    return answer;
  }
  if (action == "robot_state") {
    answer.update(ur_robot_state(*ur, available));
    return answer;
  }
  if (!running.empty())
    throw aura::sdk::Error(AURA_BUSY, "prog: " + running + " is running, so the robot is not stopped: nothing to clear");
  try {
    answer.update(ur_clear_protective_stop(*ur));
  } catch (const aura::sdk::Error& e) {
    host.warn(e.what());
    throw;
  }
  return answer;
}

}  // namespace prog
