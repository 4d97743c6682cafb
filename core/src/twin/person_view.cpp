#include "aura/twin/person_view.hpp"

#include <algorithm>

namespace aura::twin {

namespace {

constexpr const char* kRobotStatus = "robot_status";

// The twin's set_var: only variables of the schema, only values an enum allows.
void set_known(const task::Task& task, nlohmann::json& state, const std::string& name, const std::string& value) {
  const task::Variable* v = task.state.find(name);
  if (!v || !state.contains(name)) return;
  if (v->type == task::VariableType::enumeration &&
      std::find(v->values.begin(), v->values.end(), value) == v->values.end())
    return;
  state[name] = value;
}

}  // namespace

RobotDerived robot_derived(const task::Task& task, const Script& script) {
  RobotDerived out;
  if (task.state.find(kRobotStatus)) out.variables.insert(kRobotStatus);
  for (const auto& [id, step] : script.steps) {
    if (!step.by_skill) continue;
    out.steps.insert(id);
    for (const auto& [name, value] : step.state.items()) out.variables.insert(name);
  }
  return out;
}

PersonView::PersonView(const task::Task& task, const Script& script)
    : task_(task), derived_(robot_derived(task, script)), order_(task.dag.topological_order()) {}

std::optional<nlohmann::json> PersonView::filter(const nlohmann::json& event) {
  if (!event.is_object() || event.value("type", "") != "step_state") return event;
  nlohmann::json steps = nlohmann::json::object();
  if (auto it = event.find("steps"); it != event.end() && it->is_object())
    for (const auto& [id, status] : it->items())
      if (!derived_.steps.count(id)) steps[id] = status;
  nlohmann::json state = nlohmann::json::object();
  if (auto it = event.find("state"); it != event.end() && it->is_object())
    for (const auto& [name, value] : it->items())
      if (!derived_.variables.count(name)) state[name] = value;
  // The person's next step: the first pending one they do, in DAG order.
  std::string next = "none";
  for (const auto& id : order_) {
    if (derived_.steps.count(id) || id == task_.dag.start) continue;
    if (steps.value(id, std::string("pending")) == "pending") {
      next = id;
      break;
    }
  }
  set_known(task_, state, "predicted_next_action", next);
  // The person's current step as the twin derives it: the in-progress step (the last by id).
  std::string action = "none";
  for (const auto& [id, status] : steps.items())
    if (status == "in_progress" && id != task_.dag.start) action = id;
  if (const task::Node* n = task_.dag.find(action != "none" ? action : next))
    set_known(task_, state, "current_phase", n->phase);
  else if (state.contains("current_phase") && last_state_.is_object() && last_state_.contains("current_phase"))
    state["current_phase"] = last_state_["current_phase"];  // nothing left for the person: as it was
  if (steps == last_steps_ && state == last_state_) return std::nullopt;
  nlohmann::json changed = nlohmann::json::object();
  for (const auto& [name, value] : state.items())
    if (!last_state_.is_object() || !last_state_.contains(name) || last_state_[name] != value) changed[name] = value;
  if (!changed.empty()) keyframes_.push_back({{"t", event.value("t", 0.0)}, {"state", changed}});
  nlohmann::json out = event;
  out["steps"] = steps;
  out["state"] = state;
  last_steps_ = std::move(steps);
  last_state_ = std::move(state);
  return out;
}

nlohmann::json PersonView::annotations(nlohmann::json twin_annotations) const {
  nlohmann::json steps = nlohmann::json::array();
  for (const auto& s : twin_annotations.value("steps", nlohmann::json::array()))
    if (!derived_.steps.count(s.value("step", std::string()))) steps.push_back(s);
  twin_annotations["steps"] = std::move(steps);
  twin_annotations["state_keyframes"] = keyframes_;
  twin_annotations["withheld"] = {{"steps", derived_.steps}, {"variables", derived_.variables}};
  return twin_annotations;
}

}  // namespace aura::twin
