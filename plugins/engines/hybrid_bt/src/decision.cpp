#include "aura/hybrid_bt/decision.hpp"

#include <array>
#include <utility>

namespace aura::hybrid_bt {

namespace {
constexpr std::array<std::pair<DecisionType, const char*>, 6> kNames{{
    {DecisionType::wait, "WAIT"},
    {DecisionType::execute_action, "EXECUTE_ACTION"},
    {DecisionType::ask_human, "ASK_HUMAN"},
    {DecisionType::speak, "SPEAK"},
    {DecisionType::complete_task, "COMPLETE_TASK"},
    {DecisionType::abort, "ABORT"},
}};
}  // namespace

const char* to_string(DecisionType type) {
  for (const auto& [value, name] : kNames)
    if (value == type) return name;
  return "WAIT";
}

std::optional<DecisionType> decision_type_from_string(std::string_view text) {
  for (const auto& [value, name] : kNames)
    if (text == name) return value;
  return std::nullopt;
}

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
  if (with_timers) {
    nlohmann::json fired = nlohmann::json::object();
    for (const auto& [id, t] : timers) fired[id] = t;
    out["timers"] = std::move(fired);
  }
  return out;
}

}  // namespace aura::hybrid_bt
