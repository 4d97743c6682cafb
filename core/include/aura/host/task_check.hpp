// aura/host/task_check.hpp -- what `aura-host --task DIR --check` checks beyond the task
// loader, at the host level because it needs the areas above the task: the robot programs
// (action's .prog parser), the twin's performer script (twin.json), and whether a run gets
// the DAG step states its decision engine waits for.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "aura/json/diagnostic.hpp"
#include "aura/task/task.hpp"

namespace aura::host {

// Every program of the task, parsed by the .prog parser the prog executor runs
// (aura::action::load_program) with the task's named positions: each skill's program with
// the skill's parameters (an instance's over its template's; a template, whose parameters
// are chosen at run time, as a template check), then every programs/*.prog that no skill's
// program reaches (through `call`), as a template check. Returns the parser's diagnostics
// (file:line:column), each once; empty = every program parses.
std::vector<Diagnostic> check_task_programs(const task::Task& task);

// <task>/twin.json, when the task has one, checked against its schema and the task
// (aura::twin::load_script). Empty = no twin.json, or a valid one.
std::vector<Diagnostic> check_twin_script(const task::Task& task);

// Where the DAG's step states come from. A monitor *provides step states* when its
// workflow_config entry says "step_states": true (it writes steps.*); the core knows no
// plugin by name. A run *needs* them when an enabled decision engine dispatches skills after
// DAG steps (robot_skills.json "trigger_after_steps"): without step states no step ever
// completes and none of those skills runs.
struct StepStateSources {
  std::vector<std::string> needed_by;  // skills dispatched after DAG steps (empty: not needed)
  std::vector<std::string> enabled;    // enabled monitors with "step_states": true
  std::vector<std::string> disabled;   // listed but disabled ones
};
StepStateSources step_state_sources(const task::Task& task);

// Why the run as configured gets no step states although its engine needs them (one
// sentence saying what to do), or nullopt when it gets them or does not need them.
std::optional<std::string> missing_step_states(const StepStateSources& sources);

}  // namespace aura::host
