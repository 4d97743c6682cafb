// aura/action/motion_bounds.hpp -- the numeric bounds of a motion, and its timeout.
//
// Bounds (docs/configuration.md, "Limits"): a .prog wait is at most kMaxWaitSeconds and a
// speed fraction at least kMinSpeedFraction (program.hpp; the parser refuses others). The
// motion limits a backend is built with -- joint and linear velocities and accelerations,
// the UR's stop deceleration -- lie within the k{Min,Max}* ranges below:
// motion_limits_problem() says which one does not, and SimulatedUr5 and UrBackend refuse
// to start with it (std::invalid_argument), so no motion can take forever by its limits.
//
// Timeout: every motion the interpreter starts gets planned_*_s() (the twin's trapezoid
// profile at the motion's speed: for a joint move the synchronized PTP over the joint
// travel; for a linear move the slowest of its Cartesian travel, its rotation and the joint
// travel to the target's closest IK solution; for the gripper its stroke) times `factor`
// plus `margin_s`. The interpreter counts it down while the run runs (not while paused) and,
// when it runs out, stops the backend and fails the run naming the motion and both times.
// A motion whose timeout would exceed kMaxMotionSeconds is refused before it starts.
// checked_ns() is the one seconds -> nanoseconds conversion: never overflow, never NaN.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "aura/action/kinematics.hpp"

namespace aura::action {

inline constexpr double kMinJointVelocity = 0.01;       // rad/s
inline constexpr double kMaxJointVelocity = 3.15;       // rad/s (a UR5 joint's hardware limit)
inline constexpr double kMinJointAcceleration = 0.01;   // rad/s^2
inline constexpr double kMaxJointAcceleration = 40.0;   // rad/s^2
inline constexpr double kMinLinearVelocity = 0.001;     // m/s
inline constexpr double kMaxLinearVelocity = 1.0;       // m/s
inline constexpr double kMinLinearAcceleration = 0.01;  // m/s^2
inline constexpr double kMaxLinearAcceleration = 10.0;  // m/s^2
inline constexpr double kMinStopDeceleration = 0.1;     // rad/s^2 (stopj on pause / stop)
inline constexpr double kMaxStopDeceleration = 40.0;    // rad/s^2
inline constexpr double kMaxMotionSeconds = 3600.0;     // the longest timeout a motion may get

struct MotionTimeout {
  double factor = 3.0;    // >= 1: times the planned duration
  double margin_s = 5.0;  // [0, 600]: plus this
  // The Cartesian limits at speed 1 the planned duration of a linear move uses (the joint
  // limits are the interpreter's).
  double linear_velocity = 0.25;       // m/s
  double linear_acceleration = 1.2;    // m/s^2
  double angular_velocity = 1.05;      // rad/s of the flange's orientation
  double gripper_stroke_time_s = 0.7;  // full open -> closed
};

// "" when every limit is within its bounds, else "<field>: found X, expected [min, max] unit"
// for the first that is not (NaN and infinities included).
std::string motion_limits_problem(const JointLimits& limits, double linear_velocity, double linear_acceleration,
                                  double angular_velocity = 1.05);
std::string stop_deceleration_problem(double deceleration);
// "" when the policy itself is sane (factor >= 1, margin in [0, 600] s, positive limits).
std::string motion_timeout_problem(const MotionTimeout& timeout);

// seconds in [0, max_s] as nanoseconds; nullopt when NaN, negative or above max_s.
std::optional<std::int64_t> checked_ns(double seconds, double max_s);

double planned_joint_move_s(const Joints& from, const Joints& to, double speed, const JointLimits& limits);
double planned_linear_move_s(const Joints& from, const Pose& to, double speed, const JointLimits& limits,
                             const MotionTimeout& timeout);
double planned_gripper_s(double from, double to, const MotionTimeout& timeout);
// planned_s * factor + margin_s (not bounded: compare with kMaxMotionSeconds).
double motion_timeout_s(double planned_s, const MotionTimeout& timeout);

// One motion's timeout, counted down in control periods (the interpreter's).
class MotionDeadline {
 public:
  // Arms it for a motion planned to take `planned_s`; returns "" or why the motion is refused
  // (its timeout would exceed kMaxMotionSeconds, or the planned time is not a number).
  std::string arm(double planned_s, const MotionTimeout& timeout);
  void disarm() { armed_ = false; }
  // One running control period passed (nothing when not armed).
  void tick(std::int64_t period_ns) {
    if (armed_) left_ns_ -= period_ns;
  }
  bool expired() const { return armed_ && left_ns_ <= 0; }
  // "the motion did not finish within its timeout of T s (planned P s x factor + margin s); the arm was stopped"
  std::string expired_text() const;

 private:
  bool armed_ = false;
  std::int64_t left_ns_ = 0;
  double planned_s_ = 0.0, timeout_s_ = 0.0, factor_ = 0.0, margin_s_ = 0.0;
};

}  // namespace aura::action
