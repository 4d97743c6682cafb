#include "aura/task/skill_resolver.hpp"

namespace aura::task {

using nlohmann::json;

namespace {

const json* member(const json* object, std::string_view key) {
  if (!object || !object->is_object()) return nullptr;
  auto it = object->find(key);
  return it == object->end() ? nullptr : &*it;
}

std::string json_text(std::string_view text) {
  return json(std::string(text)).dump(-1, ' ', false, json::error_handler_t::replace);
}

}  // namespace

const json* SkillEntry::field(std::string_view key) const {
  if (const json* mine = member(own, key)) return mine;
  return member(base, key);
}

bool SkillEntry::owns(std::string_view key) const { return member(own, key) != nullptr; }

json SkillEntry::parameters() const {
  json out = json::object();
  for (const json* layer : {base, own})
    if (const json* p = member(layer, "parameters"); p && p->is_object())
      for (const auto& [name, value] : p->items()) out[name] = value;
  return out;
}

SkillResolution resolve_instance(const json& skill, const SkillLookup& lookup) {
  SkillResolution out;
  out.entry.own = &skill;
  const json* of = member(&skill, "instance_of");
  if (!of || !of->is_string()) return out;
  out.template_id = of->get<std::string>();
  const json* id = member(&skill, "id");
  const json* base = lookup(out.template_id);
  if (id && *id == out.template_id) out.problem = InstanceProblem::self;
  else if (!base) out.problem = InstanceProblem::unknown_template;
  else if (member(base, "instance_of")) out.problem = InstanceProblem::nested;
  else out.entry.base = base;
  return out;
}

SkillEntry resolve_instance(const Task& task, const Skill& skill) {
  const SkillResolution resolution = resolve_instance(skill.definition, [&task](std::string_view id) -> const json* {
    const Skill* found = task.find_skill(id);
    return found ? &found->definition : nullptr;
  });
  return resolution.entry;
}

std::string instance_problem_text(const SkillResolution& resolution, std::string_view known) {
  switch (resolution.problem) {
    case InstanceProblem::none: return {};
    case InstanceProblem::unknown_template:
      return "found " + json_text(resolution.template_id) + ", expected the id of a template skill: " + std::string(known);
    case InstanceProblem::nested:
      return "found " + json_text(resolution.template_id) + ", which is itself an instance, expected a template skill";
    case InstanceProblem::self: return "found the skill naming itself, expected a template skill";
  }
  return {};
}

}  // namespace aura::task
