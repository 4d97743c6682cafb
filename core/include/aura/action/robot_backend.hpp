// aura/action/robot_backend.hpp -- the one interface every robot backend implements.
//
// Implementations: SimulatedUr5 (sim_robot.hpp, the kinematic twin) and UrBackend
// (ur_backend.hpp: a real UR controller, URScript over TCP 30002, state over RTDE, the
// Robotiq gripper over its URCap socket).
//
// Contract:
//  - Commands are asynchronous: they return a CommandId (increasing) at once; the motion
//    runs in the backend. The interpreter keeps one command outstanding at a time; it is
//    finished when state().completed >= its id, and failed when state().failed == its id
//    (state().fault says why). Issuing a motion while one is running replaces nothing: it
//    fails with a fault.
//  - Time is the host's: sync(until_ns) brings the backend's state up to host time
//    `until_ns` (the twin integrates its model period by period; a real controller drains
//    its state stream up to that time). state().time_ns never passes the last until_ns.
//  - pause() brings the arm to rest within its acceleration limits and holds the rest of
//    the command; resume() continues it. stop() halts everything within one control
//    period (the safety path) and ends the current commands as failed with fault "stopped".
//  - speed_joints(velocity, a) is joint velocity mode (URScript speedj): every joint
//    accelerates toward `velocity` (rad/s) at most `a` (rad/s^2) and holds it until the next
//    speed_joints, stop() or a joint limit (the command then fails: the twin names the joint
//    and the limit; on a real controller it is a protective stop, a safety fault). A new
//    speed_joints replaces the running velocity command (which completes) instead of
//    failing; it fails with a fault while a move_* motion runs, and a move_* fails while a
//    velocity command runs. speed_joints(0) decelerates to rest and then completes. moving
//    is true while a velocity command runs; velocities reports the joints' velocity.
//    pause() brakes it to rest and holds it, resume() accelerates again.
//  - Not thread-safe: one owner calls it (the interpreter, under the executor's lock).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "aura/action/kinematics.hpp"

namespace aura::action {

using CommandId = std::uint64_t;

struct RobotState {
  std::int64_t time_ns = 0;  // host time of this sample
  Joints joints = Joints::Zero();
  Joints velocities = Joints::Zero();
  double gripper = 0.0;      // 0 open .. 1 closed
  bool compliant = false;    // force mode active
  bool moving = false;       // an arm motion is active (running or paused)
  bool gripper_moving = false;
  bool paused = false;
  CommandId completed = 0;   // every command with id <= completed has finished
  CommandId failed = 0;      // the last command that failed (0 = none)
  std::string fault;         // why `failed` failed
  bool available = true;     // false while a real controller is unreachable (commands fail)
};

// Something the backend observed that the host should hear about: "connection_lost",
// "connected", "safety" (a protective or emergency stop), with a readable message.
struct BackendEvent {
  std::string type;
  std::string message;
};

class RobotBackend {
 public:
  virtual ~RobotBackend() = default;

  virtual std::int64_t control_period_ns() const = 0;
  virtual void sync(std::int64_t until_ns) = 0;
  virtual const RobotState& state() const = 0;
  // Events since the last call (oldest first); the twin has none.
  virtual std::vector<BackendEvent> take_events() { return {}; }

  // Joint-space move to `target` at `speed` (fraction of the velocity/acceleration limits).
  virtual CommandId move_joints(const Joints& target, double speed) = 0;
  // Straight-line Cartesian move of the flange to `target` at `speed`.
  virtual CommandId move_linear(const Pose& target, double speed) = 0;
  // Joint velocity mode (see the contract above): `velocity` rad/s per joint, within the
  // backend's velocity limits; `acceleration` rad/s^2 in (0, the backend's limit].
  virtual CommandId speed_joints(const Joints& velocity, double acceleration) = 0;
  // Gripper closure 0 (open) .. 1 (closed).
  virtual CommandId set_gripper(double position) = 0;
  virtual CommandId set_compliant(bool on) = 0;

  virtual void pause() = 0;
  virtual void resume() = 0;
  virtual void stop() = 0;
  virtual void set_speed_fraction(double fraction) = 0;
};

}  // namespace aura::action
