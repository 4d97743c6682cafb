// TeleopController (aura/action/teleop_control.hpp): twist -> DLS joint velocities, limited,
// and the deadman / input-timeout state of a teleoperation stream.
#include "aura/action/teleop_control.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <stdexcept>
#include <utility>

namespace aura::action {

namespace {

// `value` with up to `decimals` decimals, trailing zeros dropped ("0.31", "0.9", "-6.283").
std::string decimal(double value, int decimals) {
  char buffer[64];
  const auto r = std::to_chars(buffer, buffer + sizeof buffer, value, std::chars_format::fixed, decimals);
  std::string s(buffer, r.ptr);
  if (s.find('.') != std::string::npos) {
    s.erase(s.find_last_not_of('0') + 1);
    if (s.back() == '.') s.pop_back();
  }
  return s == "-0" ? "0" : s;
}

std::string shown(double value) { return std::isfinite(value) ? decimal(value, 3) : "a non-finite number"; }

void require_positive(double value, const char* field) {
  if (!(value > 0.0 && std::isfinite(value)))
    throw std::invalid_argument(std::string("teleop: ") + field + " must be > 0, found " + shown(value));
}

void require_fraction(double value, const char* field) {
  if (!(value > 0.0 && value <= 1.0))
    throw std::invalid_argument(std::string("teleop: ") + field + " must be in (0, 1], found " + shown(value));
}

// Which bound a coordinate at `position` would pass if it moves at `desired` for the next
// period, coming from `present` (the rate it moves at now, which takes brake_s to brake to
// rest): +1 the upper, -1 the lower, 0 neither. Only motion toward a bound counts.
int passes(double position, double desired, double present, double lower, double upper, double period_s,
           double brake_s) {
  const double braking = (brake_s + period_s) / 2.0;
  if (desired > 0.0 && position + std::max(desired, present) * period_s + std::max(present, 0.0) * braking > upper)
    return 1;
  if (desired < 0.0 && position + std::min(desired, present) * period_s + std::min(present, 0.0) * braking < lower)
    return -1;
  return 0;
}

void add_note(std::string* notes, const std::string& note) {
  if (!notes) return;
  if (!notes->empty()) *notes += "; ";
  *notes += note;
}

}  // namespace

Joints damped_least_squares(const Jacobian& j, const Twist& v, double lambda) {
  const Jacobian a = j * j.transpose() + lambda * lambda * Jacobian::Identity();
  return j.transpose() * a.ldlt().solve(v);
}

TeleopController::TeleopController(TeleopLimits limits, JointLimits joints)
    : limits_(std::move(limits)), joints_(std::move(joints)) {
  require_positive(limits_.max_linear_velocity, "max_linear_velocity");
  require_positive(limits_.max_angular_velocity, "max_angular_velocity");
  require_positive(limits_.damping, "damping");
  require_fraction(limits_.joint_velocity_fraction, "joint_velocity_fraction");
  require_fraction(limits_.joint_acceleration_fraction, "joint_acceleration_fraction");
  require_positive(limits_.input_timeout_s, "input_timeout_s");
  static const char* const kAxes[] = {"x", "y", "z"};
  for (int k = 0; k < 3; ++k)
    if (!(limits_.workspace_min[k] < limits_.workspace_max[k]) || !std::isfinite(limits_.workspace_min[k]) ||
        !std::isfinite(limits_.workspace_max[k]))
      throw std::invalid_argument(std::string("teleop: workspace_min must be below workspace_max on every axis, not on ") +
                                  kAxes[k] + " (" + shown(limits_.workspace_min[k]) + " m, " +
                                  shown(limits_.workspace_max[k]) + " m)");
  for (int i = 0; i < 6; ++i) {
    const std::string joint = "joint limits: joint " + std::to_string(i + 1) + " ";
    if (!(joints_.lower[i] < joints_.upper[i]))
      throw std::invalid_argument("teleop: " + joint + "lower must be below upper");
    require_positive(joints_.max_velocity[i], (joint + "max_velocity").c_str());
    require_positive(joints_.max_acceleration[i], (joint + "max_acceleration").c_str());
  }
  max_velocity_ = limits_.joint_velocity_fraction * joints_.max_velocity;
  acceleration_ = limits_.joint_acceleration_fraction * joints_.max_acceleration.minCoeff();
}

void TeleopController::set_input(const TeleopInput& input) {
  if (!input.twist.allFinite()) throw std::invalid_argument("teleop: set_input: the twist has a non-finite component");
  input_ = input;
  ++inputs_;
}

TeleopCommand TeleopController::stop(std::string reason) {
  latched_ = true;
  active_ = false;
  inputs_at_stop_ = inputs_;
  TeleopCommand c;
  c.kind = TeleopCommand::Kind::stop;
  c.reason = std::move(reason);
  return c;
}

Joints TeleopController::desired_velocity(const Twist& twist, const RobotState& state, double period_s,
                                          std::string* notes) const {
  // 1. The twist within the linear and angular maxima, its direction kept.
  Twist v = twist;
  const double linear = v.head<3>().norm(), angular = v.tail<3>().norm();
  double k = 1.0;
  if (linear > limits_.max_linear_velocity) k = std::min(k, limits_.max_linear_velocity / linear);
  if (angular > limits_.max_angular_velocity) k = std::min(k, limits_.max_angular_velocity / angular);
  v *= k;

  const Joints& present = state.velocities;
  const double brake_s = present.cwiseAbs().maxCoeff() / acceleration_;  // the synchronized ramp to rest
  const Jacobian j = ur5::jacobian(state.joints);

  // 2. The workspace box: no linear component that would leave it.
  const Eigen::Vector3d position = ur5::forward(state.joints).translation();
  const Eigen::Vector3d flange_velocity = j.topRows<3>() * present;
  static const char* const kAxes[] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a) {
    const int side = passes(position[a], v[a], flange_velocity[a], limits_.workspace_min[a], limits_.workspace_max[a],
                            period_s, brake_s);
    if (side == 0) continue;
    v[a] = 0.0;
    add_note(notes, std::string("workspace: ") + (side > 0 ? "+" : "-") + kAxes[a] + " removed at the box's " +
                        (side > 0 ? "max " + shown(limits_.workspace_max[a]) : "min " + shown(limits_.workspace_min[a])) +
                        " m");
  }

  // 3. DLS; a joint that would pass a position limit is locked and the rest re-solved.
  std::array<bool, 6> locked{};
  Jacobian solving = j;
  Joints qd = damped_least_squares(solving, v, limits_.damping);
  for (int round = 0; round < 6; ++round) {
    bool more = false;
    for (int i = 0; i < 6; ++i) {
      if (locked[static_cast<std::size_t>(i)]) continue;
      const int side = passes(state.joints[i], qd[i], present[i], joints_.lower[i], joints_.upper[i], period_s, brake_s);
      if (side == 0) continue;
      locked[static_cast<std::size_t>(i)] = more = true;
      solving.col(i).setZero();
      add_note(notes, "joint " + std::to_string(i + 1) + " held at its " +
                          (side > 0 ? "upper limit " + shown(joints_.upper[i]) : "lower limit " + shown(joints_.lower[i])) +
                          " rad");
    }
    if (!more) break;
    qd = damped_least_squares(solving, v, limits_.damping);  // a zero column gives that joint exactly 0
  }

  // 4. Within the joint velocity limits, scaled uniformly.
  double scale = 1.0;
  for (int i = 0; i < 6; ++i)
    if (std::abs(qd[i]) * scale > max_velocity_[i]) scale = max_velocity_[i] / std::abs(qd[i]);
  return scale < 1.0 ? Joints(qd * scale) : qd;
}

TeleopCommand TeleopController::step(const RobotState& state, std::int64_t now_ns, double period_s) {
  if (!(period_s > 0.0 && std::isfinite(period_s)))
    throw std::invalid_argument("teleop: step: period_s must be > 0, found " + shown(period_s));
  const bool moving = state.moving || state.velocities.cwiseAbs().maxCoeff() >= kTeleopStillVelocity;
  active_ = active_ && moving;
  if (!input_) return {};
  const TeleopInput& in = *input_;
  if (latched_) {
    if (inputs_ == inputs_at_stop_ || !in.deadman) return {};
    latched_ = false;  // a new input with the deadman held
  }
  const bool asked = !in.twist.isZero(0.0);
  if (!in.deadman) return moving || asked ? stop("deadman released") : TeleopCommand{};
  const double age_s = static_cast<double>(now_ns - in.time_ns) * 1e-9;
  if (age_s > limits_.input_timeout_s) {
    if (!moving) return {};  // a stale input never starts the arm
    return stop("input lost: none for " + decimal(age_s, 2) + " s (input_timeout_s " +
                decimal(limits_.input_timeout_s, 3) + ")");
  }
  if (!asked && !moving) return {};

  TeleopCommand c;
  const Joints desired = asked ? desired_velocity(in.twist, state, period_s, &c.reason) : Joints::Zero();
  if (!moving && desired.isZero(0.0)) return c;  // hold: the limits leave nothing to do
  // 5. The change from the present velocity within one period's acceleration, scaled uniformly.
  const Joints change = desired - state.velocities;
  const double step_limit = acceleration_ * period_s;
  double s = 1.0;
  for (int i = 0; i < 6; ++i)
    if (std::abs(change[i]) * s > step_limit) s = step_limit / std::abs(change[i]);
  c.velocity = s < 1.0 ? Joints(state.velocities + s * change) : desired;
  // A present velocity beyond the limits (a measured overshoot) must not be commanded again.
  double over = 1.0;
  for (int i = 0; i < 6; ++i)
    if (std::abs(c.velocity[i]) * over > max_velocity_[i]) over = max_velocity_[i] / std::abs(c.velocity[i]);
  if (over < 1.0) c.velocity *= over;
  c.kind = TeleopCommand::Kind::velocity;
  c.acceleration = acceleration_;
  active_ = true;
  return c;
}

}  // namespace aura::action
