#include "auraplug/intent/answer.hpp"

#include <cmath>

namespace aura::intent {

using support::describe;
using support::is_status;
using support::TaskModel;
using support::Variable;

namespace {

nlohmann::json variable_schema(const Variable& v) {
  nlohmann::json s = nlohmann::json::object();
  if (v.type == "enum") {
    s["enum"] = v.values;
  } else {
    s["type"] = v.type;
    if (v.type == "integer" || v.type == "number") {
      if (v.minimum) s["minimum"] = *v.minimum;
      if (v.maximum) s["maximum"] = *v.maximum;
    }
  }
  if (!v.description.empty()) s["description"] = v.description;
  return s;
}

nlohmann::json step_ids(const TaskModel& task, const std::string& extra) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& s : task.steps) out.push_back(s.id);
  out.push_back(extra);
  return out;
}

// The accepted action, or a rejection: a step id, or `word` ("idle" / "none").
void check_action(const nlohmann::json& answer, const char* key, const std::string& word, const TaskModel& task,
                  std::string& out, std::vector<std::string>& rejected) {
  auto it = answer.find(key);
  if (it == answer.end()) {
    rejected.push_back(std::string("/") + key + ": missing");
    return;
  }
  if (it->is_string() && (it->get<std::string>() == word || task.step(it->get<std::string>()))) {
    out = it->get<std::string>();
    return;
  }
  rejected.push_back(std::string("/") + key + ": found " + describe(*it) + ", expected a step of the DAG or \"" +
                     word + "\"");
}

}  // namespace

Belief Belief::initial(const TaskModel& task) {
  Belief b;
  for (const auto& s : task.steps) b.steps[s.id] = "pending";
  if (auto vars = task.state_schema.find("variables"); vars != task.state_schema.end() && vars->is_object())
    for (const auto& [name, v] : vars->items())
      if (v.is_object() && v.contains("default")) b.state[name] = v["default"];
  return b;
}

nlohmann::json Belief::to_json() const {
  nlohmann::json j = {{"steps", nlohmann::json::object()}, {"current_action", current_action},
                      {"next_action", next_action}, {"confidence", confidence}, {"state", state}};
  for (const auto& [id, status] : steps) j["steps"][id] = status;
  return j;
}

nlohmann::json answer_schema(const TaskModel& task) {
  nlohmann::json steps = {{"type", "object"}, {"additionalProperties", false},
                          {"properties", nlohmann::json::object()}, {"required", nlohmann::json::array()}};
  for (const auto& s : task.steps) {
    steps["properties"][s.id] = {{"enum", {"completed", "in_progress", "pending"}}};
    steps["required"].push_back(s.id);
  }
  nlohmann::json state = {{"type", "object"}, {"additionalProperties", false},
                          {"properties", nlohmann::json::object()}, {"required", nlohmann::json::array()}};
  for (const auto& [name, v] : task.variables) {
    state["properties"][name] = variable_schema(v);
    state["required"].push_back(name);
  }
  return {{"type", "object"},
          {"additionalProperties", false},
          {"required", {"steps", "current_action", "next_action", "next_action_confidence", "state", "reasoning"}},
          {"properties",
           {{"steps", steps},
            {"current_action", {{"enum", step_ids(task, kIdle)}}},
            {"next_action", {{"enum", step_ids(task, kNone)}}},
            {"next_action_confidence", {{"type", "number"}, {"minimum", 0}, {"maximum", 1}}},
            {"state", state},
            {"reasoning", {{"type", "string"}}}}}};
}

namespace {

// The answered step statuses that are known ids and statuses and agree with the
// dependencies (a step completed while a dependency is pending keeps its previous status);
// the belief's steps become the candidate. Every refusal goes to v.rejected.
std::map<std::string, std::string> check_steps(const nlohmann::json& steps, const TaskModel& task,
                                               const Belief& previous, Validation& v) {
  std::map<std::string, std::string> answered;
  for (const auto& [id, status] : steps.items()) {
    if (!task.step(id)) {
      v.rejected.push_back("/steps/" + id + ": unknown step (not in the task's DAG)");
    } else if (!status.is_string() || !is_status(status.get<std::string>())) {
      v.rejected.push_back("/steps/" + id + ": found " + describe(status) +
                           ", expected completed, in_progress or pending");
    } else {
      answered[id] = status.get<std::string>();
    }
  }
  for (const auto& s : task.steps)
    if (!steps.contains(s.id)) v.rejected.push_back("/steps/" + s.id + ": missing; the previous status is kept");
  std::map<std::string, std::string> candidate = previous.steps;
  for (const auto& [id, status] : answered) candidate[id] = status;
  for (bool changed = true; changed;) {
    changed = false;
    for (const auto& s : task.steps) {
      auto it = answered.find(s.id);
      if (it == answered.end() || it->second != "completed") continue;
      for (const auto& dep : s.depends_on) {
        if (candidate[dep] != "pending") continue;
        v.rejected.push_back("/steps/" + s.id + ": completed while its dependency " + dep + " is pending");
        candidate[s.id] = previous.steps.count(s.id) ? previous.steps.at(s.id) : "pending";
        answered.erase(it);
        changed = true;
        break;
      }
    }
  }
  v.belief.steps = candidate;
  return answered;
}

// next_action_confidence in [0, 1]; false (with the refusal) otherwise.
bool check_confidence(const nlohmann::json& answer, Validation& v) {
  auto c = answer.find("next_action_confidence");
  if (c == answer.end()) {
    v.rejected.push_back("/next_action_confidence: missing");
    return false;
  }
  if (!c->is_number() || !std::isfinite(c->get<double>()) || c->get<double>() < 0 || c->get<double>() > 1) {
    v.rejected.push_back("/next_action_confidence: found " + describe(*c) + ", expected a number in [0, 1]");
    return false;
  }
  v.belief.confidence = c->get<double>();
  return true;
}

// The state variables that pass the task's checks (also written into the belief).
nlohmann::json check_state(const nlohmann::json& answer, const TaskModel& task, Validation& v) {
  nlohmann::json accepted = nlohmann::json::object();
  auto state = answer.find("state");
  if (state == answer.end()) {
    v.rejected.push_back("/state: missing");
  } else if (!state->is_object()) {
    v.rejected.push_back("/state: found " + describe(*state) + ", expected an object of state variables");
  } else {
    for (const auto& [name, value] : state->items()) {
      const std::string problem = task.check_value(name, value);
      if (!problem.empty()) {
        v.rejected.push_back("/state/" + name + ": " + problem);
        continue;
      }
      accepted[name] = value;
      v.belief.state[name] = value;
    }
  }
  return accepted;
}

}  // namespace

Validation validate_answer(const nlohmann::json& answer, const TaskModel& task, const Belief& previous) {
  Validation v;
  v.belief = previous;
  if (!answer.is_object()) {
    v.refused = true;
    v.rejected.push_back(": found " + describe(answer) + ", expected a JSON object");
    return v;
  }
  auto steps = answer.find("steps");
  if (steps == answer.end() || !steps->is_object()) {
    v.refused = true;
    v.rejected.push_back("/steps: " + (steps == answer.end() ? std::string("missing") : "found " + describe(*steps)) +
                         ", expected an object step id -> status");
    return v;
  }
  const std::map<std::string, std::string> answered = check_steps(*steps, task, previous, v);
  check_action(answer, "current_action", kIdle, task, v.belief.current_action, v.rejected);
  check_action(answer, "next_action", kNone, task, v.belief.next_action, v.rejected);
  const bool confidence_ok = check_confidence(answer, v);
  nlohmann::json accepted_state = check_state(answer, task, v);
  if (auto r = answer.find("reasoning"); r != answer.end() && r->is_string()) v.reasoning = r->get<std::string>();

  // The world learns the accepted parts; the predicted next action and its confidence go
  // to the schema's variables for them when the task declares them.
  if (!answered.empty()) {
    v.evidence["steps"] = nlohmann::json::object();
    for (const auto& [id, status] : answered) v.evidence["steps"][id] = status;
  }
  if (confidence_ok && task.check_value("predicted_next_action", v.belief.next_action).empty() &&
      task.variables.count("predicted_next_action")) {
    accepted_state["predicted_next_action"] = v.belief.next_action;
    if (task.variables.count("predicted_next_action_confidence") &&
        task.check_value("predicted_next_action_confidence", v.belief.confidence).empty())
      accepted_state["predicted_next_action_confidence"] = v.belief.confidence;
  }
  if (!accepted_state.empty()) v.evidence["state"] = accepted_state;
  if (confidence_ok && !v.evidence.empty()) v.evidence["confidence"] = v.belief.confidence;
  return v;
}

}  // namespace aura::intent
