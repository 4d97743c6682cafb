#include "aura/action/sim_robot.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "aura/action/motion_bounds.hpp"

namespace aura::action {

Trapezoid Trapezoid::plan(double distance, double max_velocity, double max_acceleration) {
  Trapezoid t;
  t.distance = std::max(0.0, distance);
  if (t.distance <= 0.0 || max_velocity <= 0.0 || max_acceleration <= 0.0) return t;
  t.acceleration = max_acceleration;
  const double ramp_distance = max_velocity * max_velocity / (2.0 * max_acceleration);
  if (2.0 * ramp_distance >= t.distance) {  // triangular: never reaches max_velocity
    t.accel_time = std::sqrt(t.distance / max_acceleration);
    t.peak_velocity = max_acceleration * t.accel_time;
  } else {
    t.accel_time = max_velocity / max_acceleration;
    t.peak_velocity = max_velocity;
    t.cruise_time = (t.distance - 2.0 * ramp_distance) / max_velocity;
  }
  t.duration = 2.0 * t.accel_time + t.cruise_time;
  return t;
}

double Trapezoid::position(double t) const {
  if (t <= 0.0) return 0.0;
  if (t >= duration) return distance;
  if (t < accel_time) return 0.5 * acceleration * t * t;
  const double ramp = 0.5 * acceleration * accel_time * accel_time;
  if (t < accel_time + cruise_time) return ramp + peak_velocity * (t - accel_time);
  const double left = duration - t;
  return distance - 0.5 * acceleration * left * left;
}

double Trapezoid::velocity(double t) const {
  if (t <= 0.0 || t >= duration) return 0.0;
  if (t < accel_time) return acceleration * t;
  if (t < accel_time + cruise_time) return peak_velocity;
  return acceleration * (duration - t);
}

// One arm motion along a path q(s), s in [0, 1], sampled at uniform s.
struct SimulatedUr5::Motion {
  enum class Mode { run, brake, hold };
  CommandId id = 0;
  std::vector<Joints> waypoints;  // q(k / (n - 1))
  double s_velocity = 0.0, s_acceleration = 0.0;  // limits on ds/dt and d2s/dt2
  Trapezoid profile;
  double profile_start = 0.0;  // s where `profile` began
  double profile_time = 0.0;
  double s = 0.0, s_dot = 0.0;
  Mode mode = Mode::run;
  bool resume_after_brake = false;

  Joints at(double path) const {
    const std::size_t segments = waypoints.size() - 1;
    const double x = std::clamp(path, 0.0, 1.0) * static_cast<double>(segments);
    const std::size_t k = std::min(static_cast<std::size_t>(x), segments - 1);
    const double f = x - static_cast<double>(k);
    return waypoints[k] + f * (waypoints[k + 1] - waypoints[k]);
  }
  void replan() {
    profile = Trapezoid::plan(1.0 - s, s_velocity, s_acceleration);
    profile_start = s;
    profile_time = 0.0;
    mode = Mode::run;
    resume_after_brake = false;
  }
};

SimulatedUr5::SimulatedUr5(SimConfig config, std::int64_t start_time_ns) : config_(std::move(config)) {
  if (const std::string problem = motion_limits_problem(config_.limits, config_.linear_velocity,
                                                        config_.linear_acceleration, config_.angular_velocity);
      !problem.empty())
    throw std::invalid_argument("sim: " + problem);
  state_.time_ns = start_time_ns;
  state_.joints = config_.initial_joints;
  state_.gripper = std::clamp(config_.initial_gripper, 0.0, 1.0);
  gripper_target_ = state_.gripper;
}

SimulatedUr5::~SimulatedUr5() = default;

void SimulatedUr5::sync(std::int64_t until_ns) {
  while (state_.time_ns + config_.control_period_ns <= until_ns) step();
}

CommandId SimulatedUr5::fail(CommandId id, std::string why) {
  state_.failed = id;
  state_.fault = std::move(why);
  state_.completed = std::max(state_.completed, id);
  return id;
}

CommandId SimulatedUr5::move_joints(const Joints& target, double speed) {
  const CommandId id = next_id_++;
  if (motion_ || velocity_) return fail(id, "a motion is already running");
  if (!(speed > 0.0 && speed <= 1.0)) return fail(id, "speed outside (0, 1]");
  if (!config_.limits.contains(target)) return fail(id, "joint target outside the joint limits");
  auto m = std::make_unique<Motion>();
  m->id = id;
  m->waypoints = {state_.joints, target};
  const Joints delta = target - state_.joints;
  double v = std::numeric_limits<double>::infinity(), a = v;
  for (int i = 0; i < 6; ++i) {
    const double d = std::abs(delta[i]);
    if (d < 1e-12) continue;
    v = std::min(v, speed * config_.limits.max_velocity[i] / d);
    a = std::min(a, speed * config_.limits.max_acceleration[i] / d);
  }
  if (!std::isfinite(v)) {  // already there
    state_.completed = std::max(state_.completed, id);
    return id;
  }
  m->s_velocity = v;
  m->s_acceleration = a;
  m->replan();
  motion_ = std::move(m);
  state_.moving = true;
  state_.paused = false;
  return id;
}

CommandId SimulatedUr5::move_linear(const Pose& target, double speed) {
  const CommandId id = next_id_++;
  if (motion_ || velocity_) return fail(id, "a motion is already running");
  if (!(speed > 0.0 && speed <= 1.0)) return fail(id, "speed outside (0, 1]");
  const Eigen::Isometry3d start = ur5::forward(state_.joints);
  const Eigen::Isometry3d goal = to_isometry(target);
  const Eigen::Quaterniond q0(start.linear()), q1(goal.linear());
  const double length = (goal.translation() - start.translation()).norm();
  const double angle = q0.angularDistance(q1);
  const double segments_needed = std::max(length / 0.002, angle / 0.01);
  if (segments_needed < 1e-9) {
    state_.completed = std::max(state_.completed, id);
    return id;
  }
  const std::size_t segments = std::clamp<std::size_t>(static_cast<std::size_t>(std::ceil(segments_needed)), 1, 5000);
  auto m = std::make_unique<Motion>();
  m->id = id;
  m->waypoints.reserve(segments + 1);
  m->waypoints.push_back(state_.joints);
  ur5::RegularizedIkOptions ik;
  ik.lambda = 1e-6;
  for (std::size_t k = 1; k <= segments; ++k) {
    const double f = static_cast<double>(k) / static_cast<double>(segments);
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.linear() = q0.slerp(f, q1).toRotationMatrix();
    pose.translation() = start.translation() + f * (goal.translation() - start.translation());
    const auto r = ur5::regularized_ik(pose, m->waypoints.back(), ik);
    if (!r.converged) return fail(id, "movel path leaves the workspace at " + std::to_string(int(f * 100)) + "% of the way");
    if (!config_.limits.contains(r.q))
      return fail(id, "movel path crosses a joint limit at " + std::to_string(int(f * 100)) + "% of the way");
    if ((r.q - m->waypoints.back()).cwiseAbs().maxCoeff() > 0.1)
      return fail(id, "movel path passes a singularity at " + std::to_string(int(f * 100)) + "% of the way");
    m->waypoints.push_back(r.q);
  }
  double v = std::numeric_limits<double>::infinity(), a = v;
  if (length > 1e-9) {
    v = speed * config_.linear_velocity / length;
    a = speed * config_.linear_acceleration / length;
  }
  if (angle > 1e-9) v = std::min(v, speed * config_.angular_velocity / angle);
  const double n = static_cast<double>(segments);
  for (std::size_t k = 1; k <= segments; ++k) {
    const Joints per_s = (m->waypoints[k] - m->waypoints[k - 1]) * n;  // dq/ds on this segment
    for (int i = 0; i < 6; ++i) {
      const double d = std::abs(per_s[i]);
      if (d < 1e-12) continue;
      v = std::min(v, speed * config_.limits.max_velocity[i] / d);
      a = std::min(a, speed * config_.limits.max_acceleration[i] / d);
    }
  }
  if (!std::isfinite(a)) a = v * 4.0;  // pure rotation: accelerate to speed in 0.25 s
  m->s_velocity = v;
  m->s_acceleration = a;
  m->replan();
  motion_ = std::move(m);
  state_.moving = true;
  state_.paused = false;
  return id;
}

CommandId SimulatedUr5::speed_joints(const Joints& velocity, double acceleration) {
  const CommandId id = next_id_++;
  if (motion_) return fail(id, "speed_joints: a move_* motion is running");
  for (int i = 0; i < 6; ++i)
    if (!(std::abs(velocity[i]) <= config_.limits.max_velocity[i] * (1.0 + 1e-9)))
      return fail(id, "speed_joints: joint " + std::to_string(i + 1) + " velocity " + std::to_string(velocity[i]) +
                          " rad/s exceeds its limit " + std::to_string(config_.limits.max_velocity[i]) + " rad/s");
  const double max_acceleration = config_.limits.max_acceleration.minCoeff();
  if (!(acceleration > 0.0 && acceleration <= max_acceleration * (1.0 + 1e-9)))
    return fail(id, "speed_joints: acceleration " + std::to_string(acceleration) + " rad/s^2 outside (0, " +
                        std::to_string(max_acceleration) + "]");
  if (velocity_) state_.completed = std::max(state_.completed, velocity_->id);  // replaced
  else joint_velocity_.setZero();  // no motion runs: the arm is at rest
  if (velocity.isZero(0.0) && joint_velocity_.isZero(0.0)) {
    velocity_.reset();
    state_.moving = false;
    state_.completed = std::max(state_.completed, id);
    return id;
  }
  velocity_ = VelocityCommand{id, velocity, acceleration};
  state_.moving = true;
  return id;
}

CommandId SimulatedUr5::set_gripper(double position) {
  const CommandId id = next_id_++;
  if (!(position >= 0.0 && position <= 1.0)) return fail(id, "gripper position outside [0, 1]");
  if (gripper_command_ != 0) state_.completed = std::max(state_.completed, gripper_command_);
  gripper_target_ = position;
  gripper_command_ = id;
  state_.gripper_moving = std::abs(position - state_.gripper) > 0.0;
  if (!state_.gripper_moving) {
    gripper_command_ = 0;
    state_.completed = std::max(state_.completed, id);
  }
  return id;
}

CommandId SimulatedUr5::set_compliant(bool on) {
  const CommandId id = next_id_++;
  state_.compliant = on;
  state_.completed = std::max(state_.completed, id);
  return id;
}

void SimulatedUr5::pause() {
  state_.paused = true;
  if (motion_ && motion_->mode == Motion::Mode::run) motion_->mode = Motion::Mode::brake;
}

void SimulatedUr5::resume() {
  state_.paused = false;
  if (!motion_) return;
  if (motion_->mode == Motion::Mode::hold) motion_->replan();
  else if (motion_->mode == Motion::Mode::brake) motion_->resume_after_brake = true;
}

void SimulatedUr5::stop() {
  CommandId last = 0;
  if (motion_) last = std::max(last, motion_->id);
  if (velocity_) last = std::max(last, velocity_->id);
  if (gripper_command_) last = std::max(last, gripper_command_);
  motion_.reset();
  velocity_.reset();
  joint_velocity_.setZero();
  gripper_command_ = 0;
  gripper_target_ = state_.gripper;
  state_.velocities.setZero();
  state_.moving = state_.gripper_moving = state_.paused = false;
  if (last) fail(last, "stopped");
}

void SimulatedUr5::set_speed_fraction(double fraction) {
  if (!(fraction > 0.0 && fraction <= 1.0))
    throw std::invalid_argument("sim: speed fraction " + std::to_string(fraction) + " outside (0, 1]");
  speed_fraction_ = fraction;
}

void SimulatedUr5::finish_motion() {
  state_.completed = std::max(state_.completed, motion_->id);
  motion_.reset();
  state_.moving = false;
}

// One period of velocity mode (see the header): ramp, integrate, stop at a joint limit.
void SimulatedUr5::step_velocity(double dt) {
  const VelocityCommand c = *velocity_;
  const double f = speed_fraction_;
  const Joints goal = state_.paused ? Joints::Zero() : Joints(c.target * f);
  const double dv = (state_.paused ? c.acceleration : c.acceleration * f * f) * dt;
  Joints v = joint_velocity_;
  for (int i = 0; i < 6; ++i) {
    const double d = goal[i] - v[i];
    v[i] = std::abs(d) <= dv ? goal[i] : v[i] + (d > 0.0 ? dv : -dv);
  }
  const Joints next = state_.joints + v * dt;
  for (int i = 0; i < 6; ++i) {
    const bool low = next[i] < config_.limits.lower[i], high = next[i] > config_.limits.upper[i];
    if (!low && !high) continue;
    velocity_.reset();
    joint_velocity_.setZero();
    state_.moving = false;
    fail(c.id, "joint " + std::to_string(i + 1) + " would cross its " + (low ? "lower" : "upper") + " limit " +
                   std::to_string(low ? config_.limits.lower[i] : config_.limits.upper[i]) + " rad");
    return;
  }
  state_.joints = next;
  joint_velocity_ = v;
  if (c.target.isZero(0.0) && v.isZero(0.0)) {
    velocity_.reset();
    state_.moving = false;
    state_.completed = std::max(state_.completed, c.id);
  }
}

void SimulatedUr5::step() {
  const double dt = static_cast<double>(config_.control_period_ns) * 1e-9;
  const Joints before = state_.joints;
  if (motion_) {
    Motion& m = *motion_;
    bool done = false;
    switch (m.mode) {
      case Motion::Mode::run: {
        m.profile_time += dt * speed_fraction_;
        m.s = m.profile_start + m.profile.position(m.profile_time);
        m.s_dot = m.profile.velocity(m.profile_time) * speed_fraction_;
        done = m.profile_time >= m.profile.duration;
        break;
      }
      case Motion::Mode::brake: {
        const double next = std::max(0.0, m.s_dot - m.s_acceleration * dt);
        m.s += 0.5 * (m.s_dot + next) * dt;
        m.s_dot = next;
        done = m.s >= 1.0;
        if (!done && next == 0.0) {
          if (m.resume_after_brake) m.replan();
          else m.mode = Motion::Mode::hold;
        }
        break;
      }
      case Motion::Mode::hold:
        break;
    }
    if (done) {
      state_.joints = m.waypoints.back();
      finish_motion();
    } else {
      state_.joints = m.at(m.s);
    }
  }
  const bool velocity_mode = velocity_.has_value();
  if (velocity_mode) step_velocity(dt);
  state_.velocities = velocity_mode ? joint_velocity_ : Joints((state_.joints - before) / dt);
  if (state_.gripper_moving && !state_.paused) {
    const double rate = dt / std::max(config_.gripper_stroke_time_s, 1e-9);
    const double diff = gripper_target_ - state_.gripper;
    if (std::abs(diff) <= rate) {
      state_.gripper = gripper_target_;
      state_.gripper_moving = false;
      state_.completed = std::max(state_.completed, gripper_command_);
      gripper_command_ = 0;
    } else {
      state_.gripper += diff > 0 ? rate : -rate;
    }
  }
  state_.time_ns += config_.control_period_ns;
  if (observer_) observer_(state_);
}

}  // namespace aura::action
