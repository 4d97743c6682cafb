#include "manual_gates.hpp"

#include <algorithm>
#include <map>

#include <spdlog/spdlog.h>

#include "aura/task/loader.hpp"

namespace aura::runtime {

namespace {

// The decision_engine config's object at `key`, or null.
const nlohmann::json* config_member(const task::Task& task, const char* key) {
  const auto& engine = task.profile.workflow.decision_engine;
  if (!engine || !engine->config.is_object()) return nullptr;
  const auto it = engine->config.find(key);
  return it == engine->config.end() ? nullptr : &*it;
}

std::string bind_problem(const DiagnosticError& error) {
  std::string why;
  for (std::size_t i = 0; i < error.diagnostics().size(); ++i) {
    if (i) why += "; ";
    why += error.diagnostics()[i].message;
  }
  return why;
}

}  // namespace

ManualGates::ManualGates(const task::Task& task) : task_(task), humans_(task::human_agents(task)) {
  if (const auto* attempts = config_member(task, "max_attempts"); attempts && attempts->is_number_integer())
    max_attempts_ = std::max<std::int64_t>(1, attempts->get<std::int64_t>());
  const auto* work = config_member(task, "active_work");
  if (!work || !work->is_object()) return;
  held_objects_ = work->value("held_objects", true);
  const auto condition = work->find("condition");
  if (condition == work->end() || !condition->is_string() || condition->get<std::string>().empty()) return;
  try {
    task::Expression expression = task::Expression::parse(condition->get<std::string>());
    if (expression.bind(task::TaskFieldTypes(task)).empty()) active_work_ = std::move(expression);
  } catch (const task::ExpressionError& error) {
    // The engine refuses to start with it; the manual gates then go without it.
    spdlog::warn("manual triggers: decision_engine active_work condition ignored: {}", error.what());
  }
}

task::GatePolicy ManualGates::policy() const {
  return {max_attempts_, held_objects_, active_work_ ? &*active_work_ : nullptr, &humans_};
}

ManualVerdict ManualGates::check(const task::Skill& skill, const nlohmann::json& parameters,
                                 const nlohmann::json& snapshot) const {
  ManualVerdict out;
  // A template runs as its instance bound to the request's arguments (as a model's answer).
  std::optional<task::Skill> bound;
  if (task::is_template(skill) || !parameters.empty()) {
    std::map<std::string, task::Value> arguments;
    for (const auto& [name, value] : parameters.items()) {
      auto converted = task::value_from_json(value);
      if (!converted) {
        out.refusal = CommandResult{false, "rejected", "parameter \"" + name + "\" of '" + skill.id + "': found " +
                                                           value.dump() + ", expected a string, number or boolean"};
        return out;
      }
      arguments.emplace(name, std::move(*converted));
    }
    try {
      if (task::is_template(skill)) bound = task::instantiate_skill(task_, skill.id, arguments);
    } catch (const DiagnosticError& error) {
      out.refusal = CommandResult{false, "rejected", "'" + skill.id + "' with parameters " + parameters.dump() + ": " +
                                                         bind_problem(error)};
      return out;
    }
  }
  const task::Skill& checked = bound ? *bound : skill;
  const task::SnapshotView view(snapshot);
  std::optional<task::Evaluation> active_work;
  const task::GatePolicy gate_policy = policy();
  // The result borrows from the touched objects: they live as long as it does.
  const std::vector<std::string> touched = task::touched_objects(task_, checked);
  const task::SkillGates gates = task::check_skill_gates(checked, {}, touched, gate_policy, view, /*check_robot=*/true,
                                                         /*asked=*/false, active_work);
  if (gates.passed()) {
    out.passed = "gates passed: not running, not already run";
    if (!checked.trigger_after_steps.empty()) out.passed += ", trigger steps completed";
    out.passed += ", robot idle";
    if (!checked.preconditions.always_true()) {
      out.passed += ", preconditions hold (";
      task::append_facts(out.passed, gates.preconditions.facts);
      out.passed += ")";
    }
    out.passed += ", no human actively working";
    return out;
  }
  std::string why = "'" + skill.id + "' refused by the decision engine's gates: ";
  task::append_gate_failure(why, gates, gate_policy);
  why += " (to start it anyway, send \"force\": true with a \"reason\")";
  out.refusal = CommandResult{false, "refused", std::move(why)};
  return out;
}

}  // namespace aura::runtime
