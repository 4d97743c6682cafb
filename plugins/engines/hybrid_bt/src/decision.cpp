#include "auraplug/hybrid_bt/decision.hpp"

namespace aura::hybrid_bt {

nlohmann::json Decision::to_json(bool with_timers) const {
  nlohmann::json out = nlohmann::json::object();
  out["type"] = to_string(type);
  out["action"] = action.empty() ? nlohmann::json() : nlohmann::json(action);
  out["target"] = target;
  // What the runtime hands the skill executor (SkillDispatcher::start merges it over the
  // skill's own parameters).
  if (type == DecisionType::execute_action && target.is_object()) out["parameters"] = target;
  out["confidence"] = confidence;
  out["message"] = message;
  out["source"] = source;
  out["trace"] = trace;
  out["nodes_visited"] = nodes_visited;
  if (!interrupts.empty()) out["interrupts"] = interrupts;
  if (with_timers) {
    nlohmann::json fired = nlohmann::json::object();
    for (const auto& [id, t] : timers) fired[id] = t;
    out["timers"] = std::move(fired);
  }
  return out;
}

}  // namespace aura::hybrid_bt
