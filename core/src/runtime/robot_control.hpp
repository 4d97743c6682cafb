// robot_control.hpp (private to aura_runtime) -- the External Control API's robot commands
// (aura/runtime/robot_command.hpp) carried out on the cycle thread.
//
// The robot is the task's first skill executor of the "prog" plugin (the generated programs
// are .prog text); without one every command is "not_supported". A move or gripper command
// passes the gates -- no safety rule holds ("safety"), no stop is latched ("stop_latched"),
// the robot is idle ("robot_busy"; a teach-in may also come during teleoperation) -- and
// then starts as a run of its generated program
// (SkillDispatcher::start_program); the executor's refusal (the program's parse, joint
// limits, reach, collision: AURA_INVALID_ARGUMENT) is "motion_refused", a robot that cannot
// take it now (unavailable, a protective stop: AURA_BUSY) "robot_unavailable". A teach-in
// needs an idle robot and asks the executor (maintain {"action": "teach"}); its answer's
// "refused" ("duplicate" / "limits" / "collision") becomes "duplicate_position" or
// "position_refused".
// Every stop (an operator's, the watchdog's, a signal's) latches moves until the operator's
// recovery (RecoverRobot) succeeds: a GUI's next move never follows a stop by itself.
// Live runs: while the robot is idle, tick() asks the executor for its state once a second
// (maintain {"action": "robot_state"}), which brings its telemetry (joints, TCP, positions)
// up to date, so GET /api/robot/pose has an answer before the first move. Offline runs are
// left as they were (no extra evidence).
// THREAD: latch(), release() and latched() from any thread; carry_out() and tick() on the
// cycle thread.
#pragma once

#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "aura/plugin/instance.hpp"
#include "aura/runtime/robot_command.hpp"
#include "aura/runtime/runtime_control.hpp"
#include "aura/runtime/skill_dispatcher.hpp"
#include "skill_ledger.hpp"

namespace aura::runtime {

class RobotControl {
 public:
  RobotControl(const std::vector<plugin::SkillExecutorInstance*>& executors, bool live);

  void tick(double t, bool idle);

  void latch(const std::string& origin, const std::string& reason);
  void release();
  std::optional<std::string> latched() const;

  // `safety`: why no motion may start now, if anything says so ("safety rule <id>: <message>
  // holds", a degraded safety-critical monitor); moves are refused with it.
  CommandResult carry_out(const RobotCommand& command, double t, SkillDispatcher& dispatcher, SkillLedger& ledger,
                          const std::optional<std::string>& safety);

 private:
  CommandResult move(const RobotCommand& command, double t, SkillDispatcher& dispatcher, SkillLedger& ledger);
  CommandResult teach(const RobotCommand& command);

  plugin::SkillExecutorInstance* executor_ = nullptr;
  bool live_ = false;
  std::optional<double> last_tick_;
  bool tick_failed_ = false;  // logged once
  mutable std::mutex mutex_;
  std::string latched_;  // why moves are held; "" when they are not
};

}  // namespace aura::runtime
