// aura/host/task_motions.hpp -- `aura-host --check`'s motion check (docs/robot.md,
// "Collision checking"): every program of the task, as the prog executor would run it,
// through aura::action::TaskMotionChecker against the task's collision scene.
//
// Runs: a skill with fixed parameters once; a template once for every binding of its
// object/region/location parameters to the task's objects and regions whose program
// parses (a binding that names no taught position is not a run the robot can make; at
// most kMaxBindings per skill); a template with other kinds of parameters, and every
// programs/*.prog no skill reaches, as a template check (motions to {key} positions are
// not checked). The named positions are checked against the limits and the scene too.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "aura/json/diagnostic.hpp"
#include "aura/task/task.hpp"

namespace aura::host {

inline constexpr std::size_t kMaxBindings = 256;

struct TaskMotionReport {
  std::vector<Diagnostic> diagnostics;  // each once
  std::string scene;                    // where the collision scene came from, or "none"
  int runs = 0;                         // program runs checked
  int motions = 0;                      // motion instructions checked
  double min_clearance = 0.0;           // m, over every checked motion
};

TaskMotionReport check_task_motions(const task::Task& task);

// One line for --check: "all clear: 120 motion(s) in 31 run(s) against <scene>, least
// clearance 0.021 m" or "3 error(s) ...".
std::string describe(const TaskMotionReport& report);

}  // namespace aura::host
