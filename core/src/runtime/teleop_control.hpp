// teleop_control.hpp (private to aura_runtime) -- teleoperation and its labels
// (runtime_control.hpp Teleop / TeleopMotion; docs/teleop.md).
//
// Controller switching is explicit: start() runs teleoperation as an operator run on the
// task's "prog" executor (SkillDispatcher::start_teleop), so the run's stop paths -- the
// operator's stop, the watchdog, signals, a degraded safety-critical monitor, a safety
// rule -- end it like any skill run, and the engine's skills, triggers and robot commands
// find the robot busy until end(). A running skill is refused (robot_busy) unless the
// request says cancel_running; then it is cancelled first. start() is refused while no
// motion may start (`safety`) or a stop is latched.
// Inputs (input(), any thread) go to the executor at once while the run is going.
// Labels: label_start(skill) opens a labeled intervention (one at a time, the skill must
// be the task's), label_end closes it, label_toggle does either (repeating the last skill);
// the run's end closes an open one. Each is a world
// event (teleop_started, teleop_ended, intervention_label_start, intervention_label_end)
// and the mode is extensions.teleop {"active", "run", "label", "interventions"} in the world
// model. summary() is summary.json's "teleop": sessions and labeled interventions.
// THREAD: input() from any thread; everything else on the cycle thread.
#pragma once

#include <atomic>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "aura/plugin/instance.hpp"
#include "aura/runtime/runtime_control.hpp"
#include "aura/runtime/skill_dispatcher.hpp"
#include "aura/task/task.hpp"
#include "skill_ledger.hpp"

namespace aura::runtime {

class TeleopControl {
 public:
  TeleopControl(const task::Task& task, const std::vector<plugin::SkillExecutorInstance*>& executors,
                world::WorldModel& world, RunOutputs& outputs);

  // `safety`: why no motion may start now (a safety rule, a hold), if anything says so;
  // `latched`: the stop that holds robot commands until a recovery, if one does.
  CommandResult carry_out(const Teleop& request, double t, SkillDispatcher& dispatcher, SkillLedger& ledger,
                          const std::optional<std::string>& safety, const std::optional<std::string>& latched);

  // Once a cycle and at the run's end: a teleoperation run the dispatcher no longer runs
  // (ended, polled finished, cancelled by a stop, an ABORT or a safety rule) ends here.
  void sync(const SkillDispatcher& dispatcher, double t);

  CommandResult input(const TeleopMotion& motion);

  // Closes an open label at the run's end.
  void finish(double t);

  nlohmann::json summary() const;

 private:
  CommandResult start(const Teleop& request, double t, SkillDispatcher& dispatcher, SkillLedger& ledger,
                      const std::optional<std::string>& safety, const std::optional<std::string>& latched);
  void finished(const SkillRun& run, double t);
  CommandResult label_start(const Teleop& request, double t);
  CommandResult label_end(const Teleop& request, double t, const std::string& closed_by);
  void publish(nlohmann::json event, double t);

  const task::Task& task_;
  plugin::SkillExecutorInstance* executor_ = nullptr;
  world::WorldModel& world_;
  RunOutputs& outputs_;
  std::atomic<std::uint64_t> run_{0};  // the teleoperation run on executor_, 0 when none
  std::optional<double> session_start_;
  std::string session_origin_;
  nlohmann::json sessions_ = nlohmann::json::array();
  struct Label {
    std::string skill, origin;
    double start = 0.0;
  };
  std::optional<Label> open_;
  std::string last_skill_;  // the skill of the last label_start (label_toggle repeats it)
  nlohmann::json interventions_ = nlohmann::json::array();
};

}  // namespace aura::runtime
