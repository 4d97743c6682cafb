// aura/host/task_report.hpp -- what aura-host prints about a task: the --check summary and
// the DAG rendered to PNG (the DOT text itself is aura::task::dag_to_dot).
#pragma once

#include <filesystem>
#include <ostream>

#include "aura/task/task.hpp"

namespace aura::host {

// The --check summary: nodes per phase, skills, state variables, active plugins.
void write_summary(std::ostream& out, const task::Task& task);

// Renders task::dag_to_dot() to a PNG by running Graphviz `dot` (found on PATH; no shell is
// involved). Throws std::runtime_error saying what failed, e.g. when dot is not installed.
void write_dag_png(const task::Task& task, const std::filesystem::path& png);

}  // namespace aura::host
