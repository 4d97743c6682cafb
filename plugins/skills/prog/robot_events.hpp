// robot_events.hpp -- a real controller's connection and safety events, as the prog
// executor reports them: log lines, world events ("robot_connection_lost",
// "robot_connected", "robot_safety", "robot_safety_cleared") and robot.status
// "unavailable" while the controller is unreachable, repeated once a second of host time so
// a run's end (which the runtime reports as "idle") does not hide it. A safety stop during
// a run names that run (interrupted_run()), so a recovery can say which run it interrupted.
// THREAD: not thread-safe; the executor calls it under its own lock.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include <aura/plugin.hpp>

#include "aura/action/robot_backend.hpp"

namespace prog {

class RobotEventReporter {
 public:
  explicit RobotEventReporter(aura::sdk::Host host) : host_(host) {}

  // The backend's events since the last call; `run` (0: none) and `skill` are the run that
  // was going.
  void report(aura::action::RobotBackend& robot, std::uint64_t run, const std::string& skill, std::int64_t now_ns);

  // Why the robot is unavailable ("" before the first loss report, and once it is back).
  const std::string& unavailable_reason() const { return unavailable_reason_; }
  // The run the last safety stop ended (0: none), until clear_interrupted().
  std::uint64_t interrupted_run() const { return interrupted_run_; }
  void clear_interrupted() { interrupted_run_ = 0; }

 private:
  void emit(const std::string& patch) const;

  aura::sdk::Host host_;
  std::uint64_t interrupted_run_ = 0;
  std::string unavailable_reason_;
  std::optional<std::int64_t> last_unavailable_ns_;
};

}  // namespace prog
