// aura/action/teleop_control.hpp -- Cartesian teleoperation as joint velocities (paper
// §4.1.2: "Cartesian twists become joint velocities by damped least squares on the UR5
// Jacobian", lambda = 0.05, a deadman button).
//
// The owner feeds operator input (set_input) as it arrives and calls step() once per control
// period with the arm's state; step() says what to send the backend for the next period:
//  - hold: nothing (at rest, no input to act on, or latched after a stop): send no command.
//  - velocity: speed_joints(velocity, acceleration) (velocity 0 = decelerate to rest).
//  - stop: RobotBackend::stop() now; `reason` says why ("deadman released", "input lost: none
//    for 0.31 s (input_timeout_s 0.25)"). Reported once; then hold until an input with the
//    deadman held arrives after it.
// The pipeline of a velocity, in order:
//  1. the twist is scaled down uniformly (its direction kept) to the linear / angular maxima;
//  2. workspace: a linear component taking the flange out of the box within the next period,
//     counting the distance the arm needs to brake from its present velocity, is removed
//     (motion along or into the box stays);
//  3. qd = J^T (J J^T + lambda^2 I)^-1 v with J = ur5::jacobian(q); a joint that would pass a
//     position limit the same way (within the next period and its braking) is locked (its
//     Jacobian column removed, the others re-solved);
//  4. qd is scaled uniformly to the joint velocity limits (fraction of JointLimits);
//  5. the change from the arm's present velocity (state.velocities) is scaled uniformly so no
//     joint changes by more than a * period in one period, a the smallest joint acceleration
//     limit times joint_acceleration_fraction, which is also the command's acceleration. From
//     rest, or along the present velocity, this keeps the direction of qd.
// With the fixed lambda the flange follows the twist with a relative error of at most
// lambda^2 / (sigma_min^2 + lambda^2) (3-4 % at the usual UR5 poses with 0.05); near a
// singularity the joint velocities stay below |v| / (2 lambda) before step 4. The arm moves while state.moving or a joint is at least kTeleopStillVelocity
// fast, whoever moves it: the owner steps the controller only while teleoperation owns the
// arm. active() is true from the first velocity command until the arm is at rest again.
// Deadman released while the arm moves or with a non-zero twist = stop; no input newer than
// input_timeout_s while it moves = stop; a stale input at rest = hold. At rest with a zero
// twist = hold; moving with a zero twist = velocity steps ramping down to exactly 0 (the
// last one is speed_joints(0)), then hold once at rest.
// THREAD: not thread-safe; one owner (the executor's control loop) calls every method.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "aura/action/robot_backend.hpp"

namespace aura::action {

using Twist = Eigen::Matrix<double, 6, 1>;  // vx vy vz (m/s), wx wy wz (rad/s) of the flange, base frame

inline constexpr double kTeleopStillVelocity = 0.005;  // rad/s: every joint slower = at rest

struct TeleopLimits {
  double max_linear_velocity = 0.25;         // m/s of the flange
  double max_angular_velocity = 1.0;         // rad/s
  double damping = 0.05;                     // DLS lambda
  double joint_velocity_fraction = 1.0;      // (0, 1] of JointLimits::max_velocity
  double joint_acceleration_fraction = 1.0;  // (0, 1] of JointLimits::max_acceleration (also the speedj acceleration)
  Eigen::Vector3d workspace_min{-0.9, -0.9, 0.0}, workspace_max{0.9, 0.9, 1.0};  // flange position box, base frame (m)
  double input_timeout_s = 0.25;             // no input this long while the arm moves = lost input
};

struct TeleopInput {
  Twist twist = Twist::Zero();
  bool deadman = false;
  std::int64_t time_ns = 0;  // host time it was received
};

struct TeleopCommand {
  enum class Kind { hold, velocity, stop };
  Kind kind = Kind::hold;
  Joints velocity = Joints::Zero();  // rad/s (velocity)
  double acceleration = 0.0;         // rad/s^2 (velocity)
  // stop: why; velocity and hold: the workspace / joint limit notes of this period ("" when none).
  std::string reason;
};

// J^T (J J^T + lambda^2 I)^-1 v.
Joints damped_least_squares(const Jacobian& j, const Twist& v, double lambda);

class TeleopController {
 public:
  // Throws std::invalid_argument naming the field when a limit is not > 0 (a fraction not in
  // (0, 1]), the workspace box is empty on an axis, or a joint limit is empty or not > 0.
  TeleopController(TeleopLimits limits, JointLimits joints);

  // Replaces the last input. Throws std::invalid_argument when the twist is not finite.
  void set_input(const TeleopInput& input);
  // The command for the next control period from the arm's state at now_ns. Throws
  // std::invalid_argument when period_s is not > 0.
  TeleopCommand step(const RobotState& state, std::int64_t now_ns, double period_s);

  // Steps 1-4 of the pipeline for `twist` at `state` (no acceleration limit); `notes`, when
  // given, receives the workspace / joint limit notes.
  Joints desired_velocity(const Twist& twist, const RobotState& state, double period_s,
                          std::string* notes = nullptr) const;

  const std::optional<TeleopInput>& last_input() const { return input_; }
  bool active() const { return active_; }    // velocity commands sent, the arm not at rest since
  bool latched() const { return latched_; }  // stopped; holds until an input with the deadman
  double acceleration() const { return acceleration_; }  // rad/s^2 of every velocity command
  const TeleopLimits& limits() const { return limits_; }
  const JointLimits& joint_limits() const { return joints_; }

 private:
  TeleopCommand stop(std::string reason);

  TeleopLimits limits_;
  JointLimits joints_;
  Joints max_velocity_;  // joint_velocity_fraction * joints_.max_velocity
  double acceleration_ = 0.0;
  std::optional<TeleopInput> input_;
  std::uint64_t inputs_ = 0;          // set_input calls so far
  std::uint64_t inputs_at_stop_ = 0;  // ... when the last stop was reported
  bool active_ = false;
  bool latched_ = false;
};

}  // namespace aura::action
