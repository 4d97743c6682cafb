#include "skill_program.hpp"

#include <aura/plugin.hpp>

namespace prog {

using aura::sdk::Error;
using nlohmann::json;

const json* find_skill_entry(const json& skills, std::string_view id) {
  for (const auto& s : skills)
    if (s.is_object() && s.contains("id") && s["id"].is_string() && s["id"].get_ref<const std::string&>() == id) return &s;
  return nullptr;
}

aura::task::SkillEntry resolve_skill(const json& skills, const std::string& skill, const json& definition) {
  const aura::task::SkillResolution resolution =
      aura::task::resolve_instance(definition, [&skills](std::string_view id) { return find_skill_entry(skills, id); });
  if (resolution.problem != aura::task::InstanceProblem::none) {
    std::string known;
    for (const auto& s : skills)
      if (s.is_object() && s.contains("id") && s["id"].is_string() && !s.contains("instance_of"))
        known += (known.empty() ? "" : ", ") + s["id"].get<std::string>();
    throw Error(AURA_INVALID_ARGUMENT, "prog: skill '" + skill + "' /instance_of: " +
                                           aura::task::instance_problem_text(resolution, known.empty() ? "(none)" : known));
  }
  return resolution.entry;
}

std::string inline_program_text(const json& inline_program, const std::string& skill) {
  if (inline_program.is_string()) return inline_program.get<std::string>();
  if (!inline_program.is_array())
    throw Error(AURA_INVALID_ARGUMENT, "prog: skill '" + skill + "' /x-inline-program: expected a string or an array of lines");
  std::string text;
  for (const auto& line : inline_program) text += (line.is_string() ? line.get<std::string>() : std::string("#")) + "\n";
  return text;
}

std::optional<std::filesystem::path> program_file(const nlohmann::json& inv, const aura::task::SkillEntry& entry,
                                                  const std::filesystem::path& task_dir) {
  std::filesystem::path file;
  const nlohmann::json* program = entry.field("program");
  if (inv.contains("program") && inv["program"].is_string()) file = inv["program"].get<std::string>();
  else if (program && program->is_string()) file = program->get<std::string>();
  else return std::nullopt;
  return file.is_absolute() ? file : task_dir / file;
}

}  // namespace prog
