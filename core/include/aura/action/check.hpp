// aura/action/check.hpp -- `aura-host --task DIR --check-program FILE`.
//
// check_program() parses FILE against DIR/named_positions.json the way the executor would
// run it: with the parameters of every skill in DIR/robot_skills.json whose "program" is
// FILE and that fixes all its parameters; otherwise (no such skill, or parameters chosen at
// run time through "parameter_kinds") as a template, where {key} tokens stay unresolved and
// the arguments holding them are checked for syntax only. Each run that parses then has its
// motions checked (task_motion_check.hpp: reach, limits, collisions with the task's
// collision scene; motions to unresolved {key} positions are not). Returns every
// diagnostic (empty = the program is valid); never throws for bad input.
#pragma once

#include <filesystem>
#include <vector>

#include "aura/json/diagnostic.hpp"

namespace aura::action {

std::vector<Diagnostic> check_program(const std::filesystem::path& task_dir,
                                      const std::filesystem::path& file);

}  // namespace aura::action
