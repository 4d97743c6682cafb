#include "aura/task/skill_gates.hpp"

#include <algorithm>
#include <set>

namespace aura::task {

namespace {

template <class... Parts>
void put(std::string& out, const Parts&... parts) {
  (out.append(std::string_view(parts)), ...);
}

std::string_view or_unknown(std::string_view value) { return value.empty() ? std::string_view("unknown") : value; }

// "Actively working" (docs/decision-engine.md): a human holds an object the skill
// touches, or the policy's active_work condition holds.
HumanActivity human_activity(const std::vector<std::string>& touched, const GatePolicy& policy,
                             const SnapshotView& view, std::optional<Evaluation>& active_work_cache) {
  HumanActivity out;
  if (policy.held_objects_block && policy.human_agents) {
    const auto& humans = *policy.human_agents;
    for (const auto& object : touched) {
      for (const std::string_view attribute : {std::string_view("location"), std::string_view("held_by")}) {
        const std::string_view value = view.object_string(object, attribute);
        if (!value.empty() && std::find(humans.begin(), humans.end(), value) != humans.end()) {
          out.active = true;
          out.object = object;
          out.attribute = attribute;
          out.holder = value;
          return out;
        }
      }
    }
  }
  if (policy.active_work) {
    if (!active_work_cache) active_work_cache = policy.active_work->evaluate(view);
    if (active_work_cache->holds) {
      out.active = true;
      out.active_work = &*active_work_cache;
    }
  }
  return out;
}

}  // namespace

bool is_template(const Skill& skill) { return !skill.parameter_kinds.empty() && !skill.instance_of; }

std::vector<std::string> touched_objects(const Task& task, const Skill& skill) {
  std::set<std::string> out;
  for (const auto& [name, value] : skill.parameters) {
    if (const auto* text = std::get_if<std::string>(&value); text && task.scene.find_object(*text)) out.insert(*text);
  }
  for (const auto& effect : skill.effects) {
    const auto dot = effect.field.find('.');
    if (dot == std::string::npos) continue;
    std::string head = effect.field.substr(0, dot);
    if (task.scene.find_object(head)) out.insert(std::move(head));
  }
  return {out.begin(), out.end()};
}

bool interruptible(const Task& task, const Skill& skill) {
  const Skill* at = &skill;
  for (int depth = 0; at && depth < 2; ++depth) {  // the skill, then its template (never nested)
    const auto it = at->definition.find("interruptible");
    if (it != at->definition.end() && it->is_boolean()) return it->get<bool>();
    at = at->instance_of ? task.find_skill(*at->instance_of) : nullptr;
  }
  return true;
}

std::vector<std::string> human_agents(const Task& task) {
  std::vector<std::string> out;
  for (const auto& agent : task.scene.agents)
    if (agent.kind == AgentKind::human) out.push_back(agent.id);
  return out;
}

SkillGates check_skill_gates(const Skill& skill, const std::vector<Skill>& instances,
                             const std::vector<std::string>& touched, const GatePolicy& policy,
                             const SnapshotView& view, bool check_robot, bool asked,
                             std::optional<Evaluation>& active_work_cache) {
  SkillGates out;
  out.robot_checked = check_robot;
  const bool templated = is_template(skill);
  out.run = view.skill_run(skill.id);
  if (out.run.status == "running") {
    out.failed = Gate::running;
    return out;
  }
  if (!templated && (out.run.status == "succeeded" || out.run.attempts() >= policy.max_attempts)) {
    out.failed = Gate::already_ran;
    return out;
  }
  if (templated && !skill.parameters.empty()) {
    out.argument_failures = view.argument_failures(skill.id, skill.parameters);
    if (out.argument_failures >= policy.max_attempts) {
      out.failed = Gate::argument_failures;
      return out;
    }
  }
  for (const std::string& step : skill.trigger_after_steps) {
    const std::string_view status = view.step(step);
    if (status != "completed") {
      out.step = step;
      out.step_status = status;
      out.failed = Gate::trigger;
      return out;
    }
  }
  if (check_robot) {
    out.robot = view.robot_status();
    if (out.robot != "idle") {
      out.failed = Gate::robot;
      return out;
    }
  }
  if (!instances.empty()) {
    out.instances_total = instances.size();
    for (const auto& instance : instances) {
      if (view.argument_failures(instance.id, instance.parameters) >= policy.max_attempts) ++out.instances_exhausted;
      else if (instance.preconditions.evaluate(view).holds) ++out.instances_meeting;
    }
    if (out.instances_meeting == 0) {
      out.failed = Gate::instances;
      return out;
    }
  }
  if (!skill.preconditions.always_true()) {
    out.preconditions = skill.preconditions.evaluate(view);
    if (!out.preconditions.holds) {
      out.failed = Gate::preconditions;
      return out;
    }
  }
  if (!asked) {
    out.human = human_activity(touched, policy, view, active_work_cache);
    if (out.human.active) out.failed = Gate::human;
  }
  return out;
}

void append_facts(std::string& out, const std::vector<Fact>& facts) {
  for (std::size_t i = 0; i < facts.size(); ++i) {
    if (i) out += "; ";
    out += facts[i].field;
    if (facts[i].value) {
      out += " == ";
      out += format_value(*facts[i].value);
    } else {
      out += " unknown";
    }
  }
}

void append_gate_failure(std::string& out, const SkillGates& gates, const GatePolicy& policy) {
  switch (gates.failed) {
    case Gate::none: break;
    case Gate::running: out += "running"; break;
    case Gate::already_ran:
      put(out, "already ran (", gates.run.status, ", ", std::to_string(gates.run.runs), " run", gates.run.runs == 1 ? "" : "s", ")");
      break;
    case Gate::argument_failures:
      put(out, "failed ", std::to_string(gates.argument_failures), " of max_attempts ", std::to_string(policy.max_attempts),
          " runs with these arguments");
      break;
    case Gate::trigger: put(out, "trigger ", gates.step, " ", or_unknown(gates.step_status)); break;
    case Gate::robot: put(out, "robot.status == ", or_unknown(gates.robot)); break;
    case Gate::instances:
      put(out, "preconditions: no arguments (of ", std::to_string(gates.instances_total), ") meet them");
      if (gates.instances_exhausted) put(out, " (", std::to_string(gates.instances_exhausted), " failed max_attempts times)");
      break;
    case Gate::preconditions:
      out += "preconditions: ";
      append_facts(out, gates.preconditions.facts);
      break;
    case Gate::human:
      out += "human active: ";
      if (!gates.human.active_work) {
        put(out, gates.human.object, ".", gates.human.attribute, " == ", gates.human.holder);
      } else {
        if (policy.active_work) out += policy.active_work->text();
        out += " (";
        append_facts(out, gates.human.active_work->facts);
        out += ")";
      }
      break;
    case Gate::affordance:
      out += "affordance: infeasible (";
      for (std::size_t i = 0; i < gates.affordance.size(); ++i) put(out, i ? "; " : "", gates.affordance[i]);
      out += ")";
      break;
  }
}

}  // namespace aura::task
