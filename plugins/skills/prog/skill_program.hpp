// Which program a skill invocation runs: the skill's entry in robot_skills.json (its
// template's under it, task/skill_resolver.hpp), and the text of an "x-inline-program" (a
// string, or an array of lines). The runtime's generated robot commands (External Control
// API) come as such an inline program in the invocation's skill_definition.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "aura/task/skill_resolver.hpp"

namespace prog {

// The skill `id` of `skills` (robot_skills.json "skills"); nullptr when it has none.
const nlohmann::json* find_skill_entry(const nlohmann::json& skills, std::string_view id);

// `definition` with its template; throws aura::sdk::Error (AURA_INVALID_ARGUMENT) naming the
// known templates when instance_of is wrong. `definition` and `skills` must outlive the entry.
aura::task::SkillEntry resolve_skill(const nlohmann::json& skills, const std::string& skill, const nlohmann::json& definition);

// The program file an invocation runs: the invocation's "program", else the entry's, relative
// to `task_dir`; nullopt when neither names one.
std::optional<std::filesystem::path> program_file(const nlohmann::json& invocation, const aura::task::SkillEntry& entry,
                                                  const std::filesystem::path& task_dir);

// The program text of x-inline-program; throws aura::sdk::Error when it is neither a string
// nor an array (a non-string line becomes a comment line, so the parser reports it).
std::string inline_program_text(const nlohmann::json& inline_program, const std::string& skill);

}  // namespace prog
