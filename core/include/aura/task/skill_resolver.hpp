// aura/task/skill_resolver.hpp -- the one rule for robot_skills.json instances.
//
// A skill with "instance_of" names a template skill. Every field the instance does not set
// is the template's, and its "parameters" are the template's with the instance's over them.
// A template is never itself an instance, nor the skill itself. The loader builds every
// Skill through this (and reports a bad instance_of as a diagnostic); the twin and the prog
// executor use it to find a skill's program and its bound parameters.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "aura/task/task.hpp"

namespace aura::task {

// A skill entry as written, and its template when it is an instance.
struct SkillEntry {
  const nlohmann::json* own = nullptr;   // never null
  const nlohmann::json* base = nullptr;  // the template; null when not an instance

  // The field as the skill sees it: its own, else the template's; null when neither has it.
  const nlohmann::json* field(std::string_view key) const;
  // Whether the skill itself sets the field (where a diagnostic about it points).
  bool owns(std::string_view key) const;
  // "parameters": the template's, then the skill's own over them (an object, maybe empty).
  nlohmann::json parameters() const;
};

// Why instance_of could not be followed.
enum class InstanceProblem { none, unknown_template, nested, self };

struct SkillResolution {
  SkillEntry entry;
  InstanceProblem problem = InstanceProblem::none;
  std::string template_id;  // the instance_of text, when there is one
};

// Looks a skill entry up by id (null when there is none).
using SkillLookup = std::function<const nlohmann::json*(std::string_view id)>;

// Follows `skill`'s instance_of (a string) through `lookup`. On a problem, entry.base is
// null and `problem` says why.
SkillResolution resolve_instance(const nlohmann::json& skill, const SkillLookup& lookup);

// The same for a loaded skill of `task` (the loader refused every bad instance_of).
SkillEntry resolve_instance(const Task& task, const Skill& skill);

// "found ..., expected ..." for a problem of `resolution` (empty when there is none);
// `known` lists the template ids a user could have meant.
std::string instance_problem_text(const SkillResolution& resolution, std::string_view known);

}  // namespace aura::task
