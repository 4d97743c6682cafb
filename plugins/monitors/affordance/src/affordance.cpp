#include "auraplug/affordance/affordance.hpp"

#include <algorithm>
#include <set>
#include <stdexcept>

#include "auraplug/support/snapshot_view.hpp"

namespace aura::affordance {
namespace {

std::string facts_text(const std::vector<task::Fact>& facts) {
  std::string out;
  for (const auto& f : facts) {
    if (!out.empty()) out += ", ";
    out += f.field + " == " + (f.value ? task::format_value(*f.value) : std::string("unknown"));
  }
  return out;
}

// Scene objects a skill touches: named by a string parameter or by an effect field.
std::set<std::string> touched_objects(const task::Task& task, const task::Skill& skill) {
  std::set<std::string> out;
  for (const auto& [name, value] : skill.parameters)
    if (const auto* s = std::get_if<std::string>(&value); s && task.scene.find_object(*s)) out.insert(*s);
  for (const auto& effect : skill.effects) {
    const auto dot = effect.field.find('.');
    if (dot == std::string::npos) continue;
    const std::string object = effect.field.substr(0, dot);
    if (task.scene.find_object(object)) out.insert(object);
  }
  return out;
}

bool is_human(const task::Task& task, std::string_view id) {
  const task::Agent* agent = task.scene.find_agent(id);
  return agent && agent->kind == task::AgentKind::human;
}

}  // namespace

Config parse_config(const nlohmann::json& j, const task::Task& task) {
  if (!j.is_object()) throw std::invalid_argument("affordance: config: expected an object");
  Config c;
  c.max_attempts = j.value("max_attempts", c.max_attempts);
  if (j.contains("reachable_regions")) {
    for (std::size_t i = 0; i < j["reachable_regions"].size(); ++i) {
      const std::string region = j["reachable_regions"][i].get<std::string>();
      if (!task.scene.find_region(region))
        throw std::invalid_argument("affordance: config /reachable_regions/" + std::to_string(i) + ": found \"" + region +
                                    "\", expected a region of initial_scene.json");
      c.reachable_regions.push_back(region);
    }
  }
  return c;
}

std::vector<SkillAffordance> assess(const task::Task& task, const Config& config, const nlohmann::json& snapshot) {
  const support::SnapshotView view(snapshot);
  std::vector<SkillAffordance> out;
  const std::string_view robot = view.robot_status();
  for (const auto& skill : task.skills) {
    SkillAffordance a{skill.id, {}};
    const auto run = view.skill_run(skill.id);
    if (run.status == "running" || run.status == "succeeded" || run.runs >= config.max_attempts)
      a.reasons.push_back("already ran (" + std::string(run.status) + ", " + std::to_string(run.runs) + " runs)");
    for (const auto& step : skill.trigger_after_steps) {
      const std::string_view status = view.step(step);
      if (status != "completed") a.reasons.push_back("step " + step + " " + std::string(status.empty() ? "unknown" : status));
    }
    if (robot != "idle") a.reasons.push_back("robot " + std::string(robot.empty() ? "unknown" : robot));
    const task::Evaluation e = skill.preconditions.evaluate(view);
    if (!e.holds)
      a.reasons.push_back(std::string(e.unknown ? "precondition undetermined: " : "precondition false: ") +
                          skill.preconditions.to_string() + " (read " + facts_text(e.facts) + ")");
    for (const auto& object : touched_objects(task, skill)) {
      const std::string_view location = view.object_string(object, "location");
      const std::string_view held_by = view.object_string(object, "held_by");
      if (is_human(task, location) || is_human(task, held_by)) {
        a.reasons.push_back(object + " held by " + std::string(is_human(task, location) ? location : held_by));
      } else if (location.empty() || location == "unknown") {
        a.reasons.push_back(object + " location unknown");
      } else if (task.scene.find_region(location) && !config.reachable_regions.empty() &&
                 std::find(config.reachable_regions.begin(), config.reachable_regions.end(), location) ==
                     config.reachable_regions.end()) {
        a.reasons.push_back(object + " at " + std::string(location) + " is out of reach");
      }
    }
    out.push_back(std::move(a));
  }
  return out;
}

nlohmann::json to_evidence(const std::vector<SkillAffordance>& affordances) {
  nlohmann::json feasible = nlohmann::json::array(), infeasible = nlohmann::json::object();
  for (const auto& a : affordances) {
    // null removes a skill that became feasible from the merged extension (RFC 7386).
    if (a.feasible()) {
      feasible.push_back(a.skill);
      infeasible[a.skill] = nullptr;
    } else {
      infeasible[a.skill] = a.reasons;
    }
  }
  return {{"extensions", {{"affordance", {{"feasible", feasible}, {"infeasible", infeasible}}}}}};
}

}  // namespace aura::affordance
