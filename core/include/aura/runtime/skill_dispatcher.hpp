// aura/runtime/skill_dispatcher.hpp -- from EXECUTE_ACTION to a skill run and back.
//
// The dispatcher maps each skill to the executor instance named by the skill's
// "executor" (a workflow_config skill_executors entry) and checks at start that the
// executor serves it. start() sends the invocation JSON
//   {"skill", "parameters", "program": absolute path|null, "skill_definition"}
// and remembers the run; poll() asks every running run for its status. A finished run is
// returned once, with its interval, so the runtime applies the skill's effects (only on
// success) and the robot becomes idle again. One run at a time: the robot is one arm.
// The running run is armed on the EmergencyStop, so any thread can cancel it at once.
// THREAD: cycle thread only.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "aura/plugin/instance.hpp"
#include "aura/runtime/emergency_stop.hpp"
#include "aura/task/task.hpp"

namespace aura::runtime {

struct SkillRun {
  std::string skill;
  std::string executor;  // instance name
  std::uint64_t run = 0;
  nlohmann::json parameters = nlohmann::json::object();
  double start_t = 0.0;
  double end_t = 0.0;
  std::int32_t state = AURA_RUN_RUNNING;  // AURA_RUN_*
  std::string message;
  double progress = 0.0;
  // An operator's robot-level move (robot_command.hpp), no task skill: it has no effects,
  // no extensions.skills entry and no place in the predicted track.
  bool operator_motion = false;
};

const char* run_state_name(std::int32_t state);  // "running", "succeeded", ...

// The name of a teleoperation run (an operator run: no skill, no intervention).
inline constexpr const char* kTeleopRunLabel = "operator:teleop";

class SkillDispatcher {
 public:
  // Throws std::runtime_error listing every skill whose executor is missing or does not
  // serve it.
  SkillDispatcher(const task::Task& task, const std::vector<plugin::SkillExecutorInstance*>& executors,
                  EmergencyStop& stop);

  bool busy() const { return current_.has_value(); }
  const std::optional<SkillRun>& current() const { return current_; }

  // Starts `skill`; `parameters` override the skill's bound ones. Throws
  // std::runtime_error when busy, unknown, or the executor refuses (its reason included).
  const SkillRun& start(const std::string& skill, const nlohmann::json& parameters, double t);
  // Why the last start() threw; "" when it did not (a manual trigger's answer says it).
  const std::string& last_refusal() const { return last_refusal_; }

  // Starts a generated program (robot_command.hpp) on `executor` as the run `label`, with
  // the program inline ("x-inline-program"). Throws plugin::PluginCallError when the
  // executor refuses it (its status says why), std::runtime_error when busy.
  const SkillRun& start_program(plugin::SkillExecutorInstance& executor, const std::string& label,
                                const std::vector<std::string>& lines, double t);

  // Starts teleoperation on `executor` as the run kTeleopRunLabel (invocation {"skill":
  // label, "teleop": true}, docs/teleop.md); throws like start_program.
  const SkillRun& start_teleop(plugin::SkillExecutorInstance& executor, double t);

  // Polls the running run; returns it once when it has finished.
  std::optional<SkillRun> poll(double t);

  // Cancels the running run (if any) and returns it as finished (cancelled).
  std::optional<SkillRun> cancel(double t, const std::string& reason);

  const std::vector<SkillRun>& finished() const { return finished_; }

 private:
  const SkillRun& start_run(const std::string& skill, const nlohmann::json& parameters, double t);
  const SkillRun& start_operator(plugin::SkillExecutorInstance& executor, const std::string& label,
                                 const nlohmann::json& invocation, double t);

  const task::Task& task_;
  EmergencyStop& stop_;
  std::map<std::string, plugin::SkillExecutorInstance*> executors_;
  std::optional<SkillRun> current_;
  std::vector<SkillRun> finished_;
  std::string last_refusal_;
};

}  // namespace aura::runtime
