// aura/action/sim_robot.hpp -- the simulated UR5 twin: kinematic, timed, with limits.
//
// Deterministic: the twin has no clock of its own. sync(until) advances it in whole control
// periods (default 8 ms = 125 Hz) of simulated time while time + period <= until, so the
// same sequence of sync() calls gives the same states bit for bit. Each period it emits one
// joint-state sample to the observer (125 Hz in simulated time).
//
// Motions follow a scalar path parameter s in [0, 1] with a trapezoidal velocity profile:
//  - move_joints: q(s) = q0 + s (q1 - q0); the profile's peak speed and acceleration are the
//    largest that keep every joint within speed * max_velocity and speed * max_acceleration,
//    so all joints start and end together (synchronized PTP).
//  - move_linear: the flange pose is interpolated (position linearly, orientation by slerp)
//    and sampled every <= 2 mm / 0.01 rad; each sample is solved by the regularized IK
//    seeded at the previous one. The profile honours the linear speed/acceleration and every
//    joint's velocity along the sampled path; a path that leaves the workspace, crosses a
//    joint limit or jumps branches (a singularity) fails before it starts.
//  - pause() decelerates s at the profile's own deceleration (within every joint's limit),
//    resume() re-plans a trapezoid over the rest of the path. stop() freezes the arm within
//    one period.
//  - speed_joints(v, a) (velocity mode) runs in whole periods: each period every joint's
//    velocity moves toward its target by at most a * dt, then q += v * dt. A joint that
//    would cross its position limit in that period stops the arm where it is (velocities
//    zero) and fails the command ("joint 2 would cross its lower limit -6.283185 rad"). The
//    command is refused (fails at once) when a target exceeds the joint's max_velocity or
//    `a` is outside (0, the smallest max_acceleration]. A zero target completes when every
//    joint is at rest; pause() brakes at `a` and holds, resume() accelerates again.
//  - set_speed_fraction(f) runs the motion profile's clock at f times real time (so
//    velocities scale by f and accelerations by f^2, like the UR speed slider); a change
//    takes effect in the next period without a ramp. Velocity mode scales the same way
//    (target f * v, acceleration f^2 * a). Braking and the gripper are not scaled.
//  - The gripper moves at a constant rate: a full stroke takes gripper_stroke_time_s.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "aura/action/robot_backend.hpp"

namespace aura::action {

struct SimConfig {
  std::int64_t control_period_ns = 8'000'000;
  JointLimits limits = JointLimits::ur5();
  double linear_velocity = 0.25;      // m/s at speed 1
  double linear_acceleration = 1.2;   // m/s^2 at speed 1
  double angular_velocity = 1.05;     // rad/s of the flange orientation at speed 1
  double gripper_stroke_time_s = 0.7; // full open -> closed
  Joints initial_joints = (Joints() << 0.0, -1.5708, 1.5708, -1.5708, -1.5708, 0.0).finished();
  double initial_gripper = 0.0;
};

// A trapezoidal (or triangular) profile covering `distance` from rest to rest.
struct Trapezoid {
  double distance = 0.0, peak_velocity = 0.0, acceleration = 0.0;
  double accel_time = 0.0, cruise_time = 0.0, duration = 0.0;
  static Trapezoid plan(double distance, double max_velocity, double max_acceleration);
  double position(double t) const;  // 0 .. distance
  double velocity(double t) const;
};

class SimulatedUr5 final : public RobotBackend {
 public:
  SimulatedUr5(SimConfig config, std::int64_t start_time_ns);
  ~SimulatedUr5() override;

  std::int64_t control_period_ns() const override { return config_.control_period_ns; }
  void sync(std::int64_t until_ns) override;
  const RobotState& state() const override { return state_; }

  CommandId move_joints(const Joints& target, double speed) override;
  CommandId move_linear(const Pose& target, double speed) override;
  CommandId speed_joints(const Joints& velocity, double acceleration) override;
  CommandId set_gripper(double position) override;
  CommandId set_compliant(bool on) override;
  void pause() override;
  void resume() override;
  void stop() override;
  void set_speed_fraction(double fraction) override;
  double speed_fraction() const { return speed_fraction_; }

  // Advances exactly one control period.
  void step();
  // Called once per control period with the new sample.
  void set_observer(std::function<void(const RobotState&)> observer) { observer_ = std::move(observer); }
  const SimConfig& config() const { return config_; }

 private:
  struct Motion;
  // The running speed_joints command.
  struct VelocityCommand {
    CommandId id = 0;
    Joints target = Joints::Zero();  // rad/s at speed fraction 1
    double acceleration = 0.0;       // rad/s^2 at speed fraction 1
  };
  CommandId fail(CommandId id, std::string why);
  void finish_motion();
  void step_velocity(double dt);

  SimConfig config_;
  RobotState state_;
  CommandId next_id_ = 1;
  std::unique_ptr<Motion> motion_;
  std::optional<VelocityCommand> velocity_;
  Joints joint_velocity_ = Joints::Zero();  // velocity mode: the joints' velocity now
  CommandId gripper_command_ = 0;
  double gripper_target_ = 0.0;
  double speed_fraction_ = 1.0;
  std::function<void(const RobotState&)> observer_;
};

}  // namespace aura::action
