#include "aura/action/motion_bounds.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "aura/action/sim_robot.hpp"

namespace aura::action {

namespace {

std::string number(double value) {
  if (std::isnan(value)) return "NaN";
  if (std::isinf(value)) return value > 0 ? "infinity" : "-infinity";
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%g", value);
  return buffer;
}

// "" when min <= value <= max (NaN is outside), else the problem.
std::string outside(const std::string& field, double value, double min, double max, const char* unit) {
  if (value >= min && value <= max) return {};
  std::string out = field;
  out.append(": found ").append(number(value)).append(", expected [").append(number(min)).append(", ");
  out.append(number(max)).append("] ").append(unit);
  return out;
}

}  // namespace

std::string motion_limits_problem(const JointLimits& limits, double linear_velocity, double linear_acceleration,
                                  double angular_velocity) {
  for (int i = 0; i < 6; ++i) {
    const std::string joint = "joint " + std::to_string(i + 1);
    if (auto p = outside(joint + " max_velocity", limits.max_velocity[i], kMinJointVelocity, kMaxJointVelocity, "rad/s");
        !p.empty())
      return p;
    if (auto p = outside(joint + " max_acceleration", limits.max_acceleration[i], kMinJointAcceleration,
                         kMaxJointAcceleration, "rad/s^2");
        !p.empty())
      return p;
  }
  if (auto p = outside("linear_velocity", linear_velocity, kMinLinearVelocity, kMaxLinearVelocity, "m/s"); !p.empty())
    return p;
  if (auto p = outside("angular_velocity", angular_velocity, kMinJointVelocity, kMaxJointVelocity, "rad/s"); !p.empty())
    return p;
  return outside("linear_acceleration", linear_acceleration, kMinLinearAcceleration, kMaxLinearAcceleration, "m/s^2");
}

std::string stop_deceleration_problem(double deceleration) {
  return outside("stop_deceleration", deceleration, kMinStopDeceleration, kMaxStopDeceleration, "rad/s^2");
}

std::string motion_timeout_problem(const MotionTimeout& t) {
  const double inf = std::numeric_limits<double>::max();
  for (auto p : {outside("motion timeout factor", t.factor, 1.0, 100.0, "(times the planned duration)"),
                 outside("motion timeout margin_s", t.margin_s, 0.0, 600.0, "s"),
                 outside("motion timeout linear_velocity", t.linear_velocity, kMinLinearVelocity, kMaxLinearVelocity, "m/s"),
                 outside("motion timeout linear_acceleration", t.linear_acceleration, kMinLinearAcceleration,
                         kMaxLinearAcceleration, "m/s^2"),
                 outside("motion timeout angular_velocity", t.angular_velocity, kMinJointVelocity, kMaxJointVelocity, "rad/s"),
                 outside("motion timeout gripper_stroke_time_s", t.gripper_stroke_time_s, 0.0, inf, "s")})
    if (!p.empty()) return p;
  return {};
}

std::optional<std::int64_t> checked_ns(double seconds, double max_s) {
  // max_s itself must convert: 9.2e9 s is the int64 nanosecond range.
  if (!(seconds >= 0.0) || !(seconds <= max_s) || !(max_s < 9.0e9)) return std::nullopt;
  return static_cast<std::int64_t>(std::llround(seconds * 1e9));
}

// The twin's synchronized PTP (sim_robot.hpp): one path parameter whose velocity and
// acceleration keep every joint within speed * its limits.
double planned_joint_move_s(const Joints& from, const Joints& to, double speed, const JointLimits& limits) {
  double v = std::numeric_limits<double>::infinity(), a = v;
  for (int i = 0; i < 6; ++i) {
    const double d = std::abs(to[i] - from[i]);
    if (!(d >= 1e-12)) continue;
    v = std::min(v, speed * limits.max_velocity[i] / d);
    a = std::min(a, speed * limits.max_acceleration[i] / d);
  }
  if (!std::isfinite(v) || !std::isfinite(a)) return 0.0;
  return Trapezoid::plan(1.0, v, a).duration;
}

double planned_linear_move_s(const Joints& from, const Pose& to, double speed, const JointLimits& limits,
                             const MotionTimeout& timeout) {
  const Eigen::Isometry3d start = ur5::forward(from);
  const Eigen::Isometry3d goal = to_isometry(to);
  const double length = (goal.translation() - start.translation()).norm();
  const double angle = Eigen::Quaterniond(start.linear()).angularDistance(Eigen::Quaterniond(goal.linear()));
  double planned = Trapezoid::plan(length, speed * timeout.linear_velocity, speed * timeout.linear_acceleration).duration;
  planned = std::max(planned, angle / (speed * timeout.angular_velocity));
  if (const auto q = ur5::closest_solution(goal, from, limits))
    planned = std::max(planned, planned_joint_move_s(from, *q, speed, limits));
  return planned;
}

double planned_gripper_s(double from, double to, const MotionTimeout& timeout) {
  return std::abs(to - from) * timeout.gripper_stroke_time_s;
}

double motion_timeout_s(double planned_s, const MotionTimeout& timeout) {
  return planned_s * timeout.factor + timeout.margin_s;
}

std::string MotionDeadline::arm(double planned_s, const MotionTimeout& timeout) {
  armed_ = false;
  const double limit = motion_timeout_s(planned_s, timeout);
  const auto ns = checked_ns(limit, kMaxMotionSeconds);
  if (!ns)
    return "the motion would take " + number(planned_s) + " s at this speed (timeout " + number(limit) +
           " s), expected a timeout of at most " + number(kMaxMotionSeconds) + " s: raise set_speed or speed_scale";
  armed_ = true;
  left_ns_ = *ns;
  planned_s_ = planned_s;
  timeout_s_ = limit;
  factor_ = timeout.factor;
  margin_s_ = timeout.margin_s;
  return {};
}

std::string MotionDeadline::expired_text() const {
  char buffer[160];
  std::snprintf(buffer, sizeof buffer, "the motion did not finish within its timeout of %.2f s (planned %.2f s x %g + %g s); the arm was stopped",
                timeout_s_, planned_s_, factor_, margin_s_);
  return buffer;
}

}  // namespace aura::action
