// teleop_session.hpp -- a teleoperation run of the prog executor (docs/teleop.md).
//
// The host starts teleoperation as a run (start() with {"teleop": true}), so every stop
// path it has -- the operator's stop, the watchdog, a signal, a degraded safety-critical
// monitor, a safety rule -- cancels it like any skill run, and nothing else can start while
// it runs. Inputs arrive through maintain {"action": "teleop_input", "run", "twist",
// "deadman", "gripper"}; each control period the session asks its TeleopController
// (aura/action/teleop_control.hpp) for the joint velocities and streams them to the backend
// (speed_joints). A released deadman stops the arm in the call that carries it; an input
// stream that stops (input_timeout_s) stops it in the first control period past the
// timeout. Each velocity command is first checked against the task's collision scene
// (when a checker is given): the joint-space line from the arm's joints over the next
// period and the braking distance at that velocity; one that collides is not sent, the arm
// is stopped ("collision ahead: ...") and stays stopped while the operator pushes on into
// the obstacle, and a command away from it moves again (from a pose already in contact, one
// whose end has more clearance). Every such stop leaves the run going: the next input with
// the deadman held moves the arm again. The run ends when the host ends it (maintain {"action": "teleop_end"}:
// succeeded) or cancels it (cancelled); the arm is stopped first in both cases.
// THREAD: not thread-safe; the executor calls it under its own lock.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "aura/action/collision.hpp"
#include "aura/action/robot_backend.hpp"
#include "aura/action/teleop_control.hpp"
#include "separation_guard.hpp"

namespace prog {

// The executor config's "teleop" block (every field optional; the defaults of TeleopLimits).
aura::action::TeleopLimits read_teleop_limits(const nlohmann::json& block);

class TeleopSession {
 public:
  // `on_stop` hears every stop the session makes, as a world event {"type": "teleop_stop",
  // "reason", "run"}.
  // `checker` (may be empty: no collision check) gives the checker of the arm's scene as it
  // is now (the held object when the gripper is closed).
  using CheckerFn = std::function<const aura::action::CollisionChecker&()>;
  TeleopSession(std::uint64_t run, const aura::action::TeleopLimits& limits, const aura::action::JointLimits& joints,
                std::function<void(const nlohmann::json&)> on_stop, CheckerFn checker = {});

  std::uint64_t run() const { return run_; }

  // One input from the host at host time `now_ns`: {"twist": [vx, vy, vz, wx, wy, wz]
  // (m/s, rad/s, base frame), "deadman": bool, "gripper": 0..1 (optional)}. Throws
  // std::invalid_argument naming the field for a malformed input. A released deadman
  // while the arm moves stops it before this returns.
  void input(const nlohmann::json& request, aura::action::RobotBackend& robot, std::int64_t now_ns);

  // Brings the arm up to host time `now_ns`, one control period at a time: each period
  // the controller's command goes to the backend, unless the separation guard (when there
  // is one, its world already observed) calls for a protective stop.
  void advance(aura::action::RobotBackend& robot, std::int64_t now_ns, SeparationGuard* guard);

  // Stops the arm (the run ends, or something outside holds it): said once with `why`.
  void stop(aura::action::RobotBackend& robot, const std::string& why);

  // For the telemetry: {"mode": "teleop", "run", "moving", "inputs", "last_stop"}.
  nlohmann::json describe() const;

 private:
  void apply(const aura::action::TeleopCommand& command, aura::action::RobotBackend& robot);
  // Why `command` may not be sent (a collision within its lookahead), if it may not.
  std::optional<std::string> collision_ahead(const aura::action::TeleopCommand& command,
                                             const aura::action::RobotBackend& robot) const;

  std::uint64_t run_;
  aura::action::TeleopController controller_;
  std::uint64_t inputs_ = 0;
  bool streaming_ = false;  // a velocity command is out
  std::string last_stop_;
  std::function<void(const nlohmann::json&)> on_stop_;
  CheckerFn checker_;
  bool blocked_ = false;  // stopped by a collision ahead; said once
};

}  // namespace prog
