#include "teleop_session.hpp"

#include <cstdio>
#include <stdexcept>

namespace prog {

using nlohmann::json;
namespace act = aura::action;

namespace {

double number_at(const json& block, const char* key, double fallback) {
  const auto it = block.find(key);
  return it == block.end() ? fallback : it->get<double>();
}

Eigen::Vector3d three(const json& a) { return {a[0].get<double>(), a[1].get<double>(), a[2].get<double>()}; }

}  // namespace

act::TeleopLimits read_teleop_limits(const json& block) {
  act::TeleopLimits l;
  if (!block.is_object()) return l;
  l.max_linear_velocity = number_at(block, "max_linear_velocity", l.max_linear_velocity);
  l.max_angular_velocity = number_at(block, "max_angular_velocity", l.max_angular_velocity);
  l.damping = number_at(block, "damping", l.damping);
  l.joint_velocity_fraction = number_at(block, "joint_velocity_fraction", l.joint_velocity_fraction);
  l.joint_acceleration_fraction = number_at(block, "joint_acceleration_fraction", l.joint_acceleration_fraction);
  l.input_timeout_s = number_at(block, "input_timeout_s", l.input_timeout_s);
  if (const auto w = block.find("workspace"); w != block.end()) {
    l.workspace_min = three((*w)["min"]);
    l.workspace_max = three((*w)["max"]);
  }
  return l;
}

TeleopSession::TeleopSession(std::uint64_t run, const act::TeleopLimits& limits, const act::JointLimits& joints,
                             std::function<void(const json&)> on_stop, CheckerFn checker)
    : run_(run), controller_(limits, joints), on_stop_(std::move(on_stop)), checker_(std::move(checker)) {}

void TeleopSession::input(const json& request, act::RobotBackend& robot, std::int64_t now_ns) {
  const json& twist = request.contains("twist") ? request["twist"] : json();
  if (!twist.is_array() || twist.size() != 6)
    throw std::invalid_argument("teleop_input /twist: expected 6 numbers [vx, vy, vz, wx, wy, wz] (m/s, rad/s), found " +
                                twist.dump());
  act::TeleopInput in;
  for (std::size_t i = 0; i < 6; ++i) {
    if (!twist[i].is_number()) throw std::invalid_argument("teleop_input /twist/" + std::to_string(i) + ": expected a number");
    in.twist[static_cast<Eigen::Index>(i)] = twist[i].get<double>();
  }
  if (!request.contains("deadman") || !request["deadman"].is_boolean())
    throw std::invalid_argument("teleop_input /deadman: expected true (held) or false (released)");
  in.deadman = request["deadman"].get<bool>();
  in.time_ns = now_ns;
  std::optional<double> gripper;
  if (request.contains("gripper") && !request["gripper"].is_null()) {
    const json& g = request["gripper"];
    if (!g.is_number() || g.get<double>() < 0.0 || g.get<double>() > 1.0)
      throw std::invalid_argument("teleop_input /gripper: expected a closure in [0, 1] (0 open), found " + g.dump());
    gripper = g.get<double>();
  }
  ++inputs_;
  controller_.set_input(in);
  if (!in.deadman && (streaming_ || robot.state().moving))  // the release acts now, not at the next period
    apply(controller_.step(robot.state(), now_ns, static_cast<double>(robot.control_period_ns()) * 1e-9), robot);
  if (gripper && in.deadman) (void)robot.set_gripper(*gripper);
}

void TeleopSession::advance(act::RobotBackend& robot, std::int64_t now_ns, SeparationGuard* guard) {
  const std::int64_t period = robot.control_period_ns();
  while (robot.state().time_ns + period <= now_ns) {
    const act::RobotState& s = robot.state();
    const std::int64_t t = s.time_ns;
    if (guard && guard->evaluate(static_cast<double>(t) * 1e-9, s) &&
        guard->command().mode == act::SeparationMode::protective_stop)
      stop(robot, "separation protective stop: " + guard->describe().dump());
    else
      apply(controller_.step(s, t, static_cast<double>(period) * 1e-9), robot);
    robot.sync(t + period);
  }
}

void TeleopSession::apply(const act::TeleopCommand& command, act::RobotBackend& robot) {
  switch (command.kind) {
    case act::TeleopCommand::Kind::hold:
      streaming_ = false;
      return;
    case act::TeleopCommand::Kind::velocity:
      if (const auto hit = collision_ahead(command, robot)) {
        if (!blocked_) stop(robot, *hit);
        blocked_ = true;
        streaming_ = false;
        return;
      }
      blocked_ = false;
      (void)robot.speed_joints(command.velocity, command.acceleration);
      streaming_ = true;
      return;
    case act::TeleopCommand::Kind::stop:
      stop(robot, command.reason);
      return;
  }
}

std::optional<std::string> TeleopSession::collision_ahead(const act::TeleopCommand& command,
                                                         const act::RobotBackend& robot) const {
  if (!checker_ || command.velocity.isZero(0.0)) return std::nullopt;
  const act::Joints& q = robot.state().joints;
  const double period = static_cast<double>(robot.control_period_ns()) * 1e-9;
  const double a = command.acceleration > 0.0 ? command.acceleration : 1.0;
  // The next period at this velocity and the braking from it, per joint.
  const act::Joints ahead = q + command.velocity * period + command.velocity.cwiseProduct(command.velocity.cwiseAbs()) / (2.0 * a);
  const act::CollisionChecker& checker = checker_();
  const act::SegmentReport segment = checker.check_segment(q, ahead);  // its first sample is q itself
  if (!segment.collides) return std::nullopt;
  act::CollisionReport hit = segment.closest;
  if (segment.t == 0.0) {  // already in contact: only a motion that gains clearance
    const act::CollisionReport there = checker.check(ahead);
    if (there.clearance > hit.clearance) return std::nullopt;
    hit = there;
  }
  char clearance[32];
  std::snprintf(clearance, sizeof clearance, "%.3f", hit.clearance);
  return "collision ahead: " + hit.body_a + " would reach " + hit.body_b + " (clearance " + clearance + " m)";
}

void TeleopSession::stop(act::RobotBackend& robot, const std::string& why) {
  robot.stop();
  streaming_ = false;
  last_stop_ = why;
  if (on_stop_) on_stop_(json{{"type", "teleop_stop"}, {"reason", why}, {"run", run_}});
}

json TeleopSession::describe() const {
  return {{"mode", "teleop"}, {"run", run_}, {"moving", streaming_}, {"inputs", inputs_},
          {"last_stop", last_stop_.empty() ? json(nullptr) : json(last_stop_)}};
}

}  // namespace prog
