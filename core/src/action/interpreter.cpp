#include "aura/action/interpreter.hpp"

#include <algorithm>
#include <cmath>

namespace aura::action {

const char* to_string(RunState state) {
  switch (state) {
    case RunState::running: return "running";
    case RunState::paused: return "paused";
    case RunState::succeeded: return "succeeded";
    case RunState::failed: return "failed";
    case RunState::stopped: return "stopped";
    case RunState::interrupted: return "interrupted";
  }
  return "unknown";
}

namespace {
template <class T>
bool holds(const Step& s) {
  return std::holds_alternative<T>(s.operation);
}
}  // namespace

Interpreter::Interpreter(Program program, RobotBackend& backend, const NamedPositions& positions,
                         InterpreterOptions options)
    : program_(std::move(program)), backend_(backend), positions_(positions), options_(std::move(options)) {
  compliant_ = backend_.state().compliant;
}

double Interpreter::now_s() const { return static_cast<double>(backend_.state().time_ns) * 1e-9; }

double Interpreter::progress() const {
  if (state_ == RunState::succeeded || program_.steps.empty()) return 1.0;
  return static_cast<double>(pc_) / static_cast<double>(program_.steps.size());
}

const Step* Interpreter::current_step() const {
  return pc_ < program_.steps.size() ? &program_.steps[pc_] : nullptr;
}

void Interpreter::advance_to(std::int64_t now_ns) {
  const std::int64_t period = backend_.control_period_ns();
  process();
  while (backend_.state().time_ns + period <= now_ns) {
    backend_.sync(backend_.state().time_ns + period);
    if (state_ == RunState::running && step_active_ && pc_ < program_.steps.size() &&
        holds<Wait>(program_.steps[pc_]))
      wait_left_ns_ -= period;
    if (state_ == RunState::running && step_active_) deadline_.tick(period);
    process();
  }
}

void Interpreter::pause() {
  if (state_ != RunState::running) return;
  state_ = RunState::paused;
  backend_.pause();
}

void Interpreter::resume() {
  if (state_ != RunState::paused) return;
  state_ = RunState::running;
  backend_.resume();
}

void Interpreter::stop() {
  if (is_terminal(state_)) return;
  backend_.stop();
  if (compliant_) backend_.set_compliant(false);
  state_ = RunState::stopped;
  message_ = "stopped by the operator";
  if (step_active_ && pc_ < program_.steps.size()) record(program_.steps[pc_], step_start_s_, "stopped");
  step_active_ = false;
}

void Interpreter::safety_interrupt(const std::string& reason) {
  if (is_terminal(state_)) return;
  backend_.stop();
  if (compliant_) backend_.set_compliant(false);
  state_ = RunState::interrupted;
  message_ = "safety interrupt: " + reason;
  if (pc_ < program_.steps.size())
    record(program_.steps[pc_], step_active_ ? step_start_s_ : now_s(), "interrupted: " + reason);
  step_active_ = false;
}

void Interpreter::record(const Step& step, double start_s, std::string result) {
  ProgramEvent e{step.program, step.file, step.line, step.text, start_s, now_s(), std::move(result), std::move(step_path_)};
  step_path_.clear();
  waypoints_left_.clear();
  events_.push_back(std::move(e));
  if (sink_) sink_(events_.back());
}

void Interpreter::fail(const std::string& why) {
  const Step& s = program_.steps[pc_];
  record(s, step_start_s_, "failed: " + why);
  state_ = RunState::failed;
  message_ = s.file + ":" + std::to_string(s.line) + ": " + s.text + ": " + why;
  step_active_ = false;
  if (restore_compliant_ || compliant_) backend_.set_compliant(false);
}

std::optional<Joints> Interpreter::joints_of(const std::string& name) const {
  const NamedPosition* p = positions_.find(name);
  if (!p) return std::nullopt;
  if (p->joints) return p->joints;
  return ur5::closest_solution(to_isometry(*p->pose), backend_.state().joints, options_.limits);
}

bool Interpreter::evaluate(const Condition& c) const {
  bool value = false;
  const RobotState& st = backend_.state();
  switch (c.kind) {
    case Condition::Kind::gripper_closed: value = st.gripper > options_.gripper_closed_threshold; break;
    case Condition::Kind::gripper_open: value = st.gripper <= options_.gripper_closed_threshold; break;
    case Condition::Kind::near: {
      const auto q = joints_of(c.name);
      value = q && (st.joints - *q).cwiseAbs().maxCoeff() <= c.tolerance;
      break;
    }
  }
  return c.negated ? !value : value;
}

void Interpreter::process() {
  while (state_ == RunState::running) {
    if (pc_ >= program_.steps.size()) {
      state_ = RunState::succeeded;
      return;
    }
    if (!step_active_) {
      begin(pc_);
      continue;
    }
    if (!finish_current()) return;
  }
}

bool Interpreter::start_joint_move(const Step& step, const Joints& target, std::optional<bool> plan, double speed) {
  waypoints_left_.clear();
  step_path_.clear();
  move_speed_ = speed;
  if (!options_.joint_move) return true;
  JointMove m = options_.joint_move(step, backend_.state().joints, target, plan);
  if (!m.error.empty() || m.waypoints.empty()) {
    step_active_ = true;
    fail(m.error.empty() ? std::string("the motion guard gave no waypoints") : m.error);
    return false;
  }
  waypoints_left_ = std::move(m.waypoints);
  step_path_ = std::move(m.planned_path);
  return true;
}

CommandId Interpreter::first_waypoint(const Joints& target, double speed) {
  if (waypoints_left_.empty()) return backend_.move_joints(target, speed);
  const Joints first = waypoints_left_.front();
  waypoints_left_.erase(waypoints_left_.begin());
  return backend_.move_joints(first, speed);
}

bool Interpreter::finish_current() {
  const Step& s = program_.steps[pc_];
  if (holds<Wait>(s)) {
    if (wait_left_ns_ > 0) return false;
  } else {
    const RobotState& st = backend_.state();
    if (command_ && st.failed == *command_) {
      fail(st.fault);
      return false;
    }
    if (command_ && st.completed < *command_) {
      if (deadline_.expired()) {
        backend_.stop();
        fail(deadline_.expired_text());
      }
      return false;
    }
    if (!waypoints_left_.empty()) {  // a planned path: on to its next waypoint
      const Joints next = waypoints_left_.front();
      waypoints_left_.erase(waypoints_left_.begin());
      command_ = backend_.move_joints(next, move_speed_);
      return false;
    }
  }
  deadline_.disarm();
  if (restore_compliant_) {
    backend_.set_compliant(true);
    restore_compliant_ = false;
  }
  command_.reset();
  step_active_ = false;
  record(s, step_start_s_, "ok");
  ++pc_;
  return true;
}

void Interpreter::begin(std::size_t index) {
  const Step& s = program_.steps[index];
  step_start_s_ = now_s();
  const double speed = std::clamp(speed_ * options_.speed_scale, 1e-6, 1.0);
  const RobotState& now = backend_.state();
  // Arms the command's timeout; false (the run failed) when it would be too long.
  auto timed = [&](double planned_s) {
    step_active_ = true;
    const std::string refused = deadline_.arm(planned_s, options_.motion_timeout);
    if (!refused.empty()) fail(refused);
    return refused.empty();
  };
  auto start_motion = [&](double planned_s, auto issue) {
    if (!timed(planned_s)) return;
    if (compliant_) {
      backend_.set_compliant(false);
      restore_compliant_ = true;
    }
    command_ = issue();
    step_active_ = true;
  };
  // A joint move's planned duration: along the motion guard's waypoints, or straight to the target.
  auto joint_path_s = [&](const Joints& target) {
    if (waypoints_left_.empty()) return planned_joint_move_s(now.joints, target, speed, options_.limits);
    double total = 0.0;
    Joints from = now.joints;
    for (const Joints& w : waypoints_left_) {
      total += planned_joint_move_s(from, w, speed, options_.limits);
      from = w;
    }
    return total;
  };
  auto instant = [&](std::string result = "ok") {
    record(s, step_start_s_, std::move(result));
    ++pc_;
  };
  std::visit(
      [&](const auto& op) {
        using T = std::decay_t<decltype(op)>;
        if constexpr (std::is_same_v<T, MoveJoints>) {
          if (start_joint_move(s, op.target, op.plan, speed))
            start_motion(joint_path_s(op.target), [&] { return first_waypoint(op.target, speed); });
        } else if constexpr (std::is_same_v<T, MoveNamedJoints>) {
          const auto q = joints_of(op.name);
          if (!q) {
            step_active_ = true;
            return fail(positions_.contains(op.name) ? "no IK solution for '" + op.name + "' within the joint limits"
                                                     : "unknown named position '" + op.name + "'");
          }
          if (start_joint_move(s, *q, op.plan, speed))
            start_motion(joint_path_s(*q), [&] { return first_waypoint(*q, speed); });
        } else if constexpr (std::is_same_v<T, MovePose>) {
          start_motion(planned_linear_move_s(now.joints, op.target, speed, options_.limits, options_.motion_timeout),
                       [&] { return backend_.move_linear(op.target, speed); });
        } else if constexpr (std::is_same_v<T, MoveNamedPose>) {
          const NamedPosition* p = positions_.find(op.name);
          if (!p) {
            step_active_ = true;
            return fail("unknown named position '" + op.name + "'");
          }
          const Pose target = positions_.pose_of(*p);
          start_motion(planned_linear_move_s(now.joints, target, speed, options_.limits, options_.motion_timeout),
                       [&] { return backend_.move_linear(target, speed); });
        } else if constexpr (std::is_same_v<T, MoveRelative>) {
          step_active_ = true;
          const NamedPosition* p = positions_.find(op.reference);
          const auto q_ref = joints_of(op.reference);
          if (!p || !q_ref) return fail("no reference configuration for '" + op.reference + "'");
          Eigen::Isometry3d target = to_isometry(positions_.pose_of(*p));
          target.translation() += op.offset;
          const auto r = ur5::regularized_ik(target, *q_ref);
          if (!r.converged || !options_.limits.contains(r.q))
            return fail("target out of reach on the reference's IK branch");
          if (start_joint_move(s, r.q, std::nullopt, speed))
            start_motion(joint_path_s(r.q), [&] { return first_waypoint(r.q, speed); });
        } else if constexpr (std::is_same_v<T, Wait>) {
          // The parser bounds a wait; clamp again so no program built in code overflows.
          wait_left_ns_ = checked_ns(std::min(op.seconds, kMaxWaitSeconds), kMaxWaitSeconds).value_or(0);
          step_active_ = true;
          command_.reset();
        } else if constexpr (std::is_same_v<T, SetGripper>) {
          if (timed(planned_gripper_s(now.gripper, op.position, options_.motion_timeout)))
            command_ = backend_.set_gripper(op.position);
        } else if constexpr (std::is_same_v<T, SetSpeed>) {
          speed_ = op.fraction;
          instant();
        } else if constexpr (std::is_same_v<T, SetCompliant>) {
          compliant_ = op.on;
          backend_.set_compliant(op.on);
          instant();
        } else if constexpr (std::is_same_v<T, Stop>) {
          instant();
          pc_ = program_.steps.size();
        } else if constexpr (std::is_same_v<T, JumpUnless>) {
          const bool value = evaluate(op.condition);
          record(s, step_start_s_, value ? "true" : "false");
          pc_ = value ? pc_ + 1 : op.target;
        } else if constexpr (std::is_same_v<T, Jump>) {
          pc_ = op.target;
        } else if constexpr (std::is_same_v<T, EnterCall>) {
          open_calls_.emplace_back(index, step_start_s_);
          ++pc_;
        } else if constexpr (std::is_same_v<T, ExitCall>) {
          double start = step_start_s_;
          if (!open_calls_.empty()) {
            start = open_calls_.back().second;
            open_calls_.pop_back();
          }
          record(s, start, "ok");
          ++pc_;
        }
      },
      s.operation);
}

}  // namespace aura::action
