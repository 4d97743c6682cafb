#include "aura/action/motion_check.hpp"

#include "aura/action/motion_guard.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <set>

namespace aura::action {

namespace {

constexpr double kLinearStep = 0.01;    // m between movel samples
constexpr double kAngularStep = 0.05;   // rad between movel samples
constexpr double kBranchJump = 0.3;     // rad: a larger joint change between samples is a singularity
constexpr std::size_t kMaxLinearSamples = 2000;

std::string metres(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", v);
  return buf;
}

std::string percent(double t) { return std::to_string(static_cast<int>(std::lround(t * 100.0))) + "%"; }

// One way through the program: where it is and what it knows.
struct PathState {
  std::size_t pc = 0;
  std::optional<Joints> q;
  double speed = 1.0;
  double gripper = 0.0;
};

class Checker {
 public:
  Checker(const Program& program, const NamedPositions& positions, CollisionChecker& checker,
          const MotionCheckOptions& options)
      : program_(program), positions_(positions), checker_(checker), options_(options) {
    // The k-th motion instruction of the flattened program is segment k.
    int k = 0;
    for (const Step& s : program_.steps) {
      const bool motion = std::visit(
          [](const auto& op) {
            using T = std::decay_t<decltype(op)>;
            return std::is_same_v<T, MoveJoints> || std::is_same_v<T, MoveNamedJoints> ||
                   std::is_same_v<T, MovePose> || std::is_same_v<T, MoveNamedPose> || std::is_same_v<T, MoveRelative>;
          },
          s.operation);
      segment_.push_back(motion ? ++k : 0);
    }
    result_.min_clearance = std::numeric_limits<double>::infinity();
  }

  MotionCheckResult run() {
    const std::optional<HeldObject> held_before = checker_.scene().held;
    std::vector<PathState> pending{PathState{0, options_.start, 1.0, options_.start_gripper}};
    std::size_t paths = 1;
    while (!pending.empty()) {
      PathState st = pending.back();
      pending.pop_back();
      follow(st, pending, paths);
    }
    checker_.set_held(held_before);
    return std::move(result_);
  }

 private:
  bool closed(double gripper) const { return gripper > options_.gripper_closed_threshold; }

  void attach(double gripper) {
    const bool want = closed(gripper) && options_.held_when_closed.has_value();
    if (want != checker_.scene().held.has_value()) checker_.set_held(want ? options_.held_when_closed : std::nullopt);
  }

  // Runs one path to its end, queueing the other side of every undecidable branch.
  void follow(PathState st, std::vector<PathState>& pending, std::size_t& paths) {
    attach(st.gripper);
    while (st.pc < program_.steps.size()) {
      const Step& s = program_.steps[st.pc];
      std::size_t next = st.pc + 1;
      bool stop = false;
      std::visit(
          [&](const auto& op) {
            using T = std::decay_t<decltype(op)>;
            if constexpr (std::is_same_v<T, SetSpeed>) {
              st.speed = op.fraction;
            } else if constexpr (std::is_same_v<T, SetGripper>) {
              st.gripper = op.position;
              attach(st.gripper);
            } else if constexpr (std::is_same_v<T, Stop>) {
              stop = true;
            } else if constexpr (std::is_same_v<T, Jump>) {
              next = op.target;
            } else if constexpr (std::is_same_v<T, JumpUnless>) {
              const std::optional<bool> value = evaluate(op.condition, st);
              if (!value) {
                if (paths < options_.max_paths) {
                  ++paths;
                  PathState other = st;
                  other.pc = op.target;
                  pending.push_back(other);
                }
              } else if (!*value) {
                next = op.target;
              }
            } else if constexpr (std::is_same_v<T, MoveJoints> || std::is_same_v<T, MoveNamedJoints> ||
                                 std::is_same_v<T, MovePose> || std::is_same_v<T, MoveNamedPose> ||
                                 std::is_same_v<T, MoveRelative>) {
              ++result_.motions;
              st.q = motion(s, op, st);
            }
          },
          s.operation);
      if (stop) return;
      st.pc = next;
    }
  }

  std::optional<bool> evaluate(const Condition& c, const PathState& st) const {
    bool value = false;
    switch (c.kind) {
      case Condition::Kind::gripper_closed: value = closed(st.gripper); break;
      case Condition::Kind::gripper_open: value = !closed(st.gripper); break;
      case Condition::Kind::near: {
        if (!st.q) return std::nullopt;
        const auto q = joints_of(c.name, *st.q);
        value = q && (*st.q - *q).cwiseAbs().maxCoeff() <= c.tolerance;
        break;
      }
    }
    return c.negated ? !value : value;
  }

  std::optional<Joints> joints_of(const std::string& name, const std::optional<Joints>& current) const {
    const NamedPosition* p = positions_.find(name);
    if (!p) return std::nullopt;
    if (p->joints) return p->joints;
    return ur5::closest_solution(to_isometry(*p->pose), current.value_or(Joints::Zero()), options_.limits);
  }

  void report(const Step& s, const std::string& what) {
    std::string message = "program " + s.program + ", segment " + std::to_string(segment_[index_of(s)]) + " (" +
                          s.text + "): " + what;
    Diagnostic d{s.file, "", s.line, s.column, std::move(message)};
    if (seen_.insert(d.to_string()).second) result_.diagnostics.push_back(std::move(d));
  }

  std::size_t index_of(const Step& s) const { return static_cast<std::size_t>(&s - program_.steps.data()); }

  // Checks the joint path; true when it is free.
  bool collisions(const Step& s, const std::vector<Joints>& path) {
    const SegmentReport r = checker_.check_path(path);
    result_.samples += r.samples;
    result_.min_clearance = std::min(result_.min_clearance, r.closest.clearance);
    if (!r.collides) return true;
    const std::string where = path.size() == 1 ? "at its target" : "at " + percent(r.t) + " of the segment";
    report(s, r.closest.body_a + " collides with " + r.closest.body_b + " (clearance " + metres(r.closest.clearance) +
                  " m) " + where);
    return false;
  }

  // A joint-space move to q1 (movej, moverelative); `plan` is its plan= argument.
  std::optional<Joints> joint_move(const Step& s, const Joints& q1, const PathState& st, std::optional<bool> plan = std::nullopt) {
    if (!q1.allFinite() || !options_.limits.contains(q1)) {
      report(s, "target outside the joint limits");
      return std::nullopt;
    }
    if (st.q && plan.value_or(options_.plan_by_default) && checker_.check_segment(*st.q, q1).collides)
      planned(s, *st.q, q1);
    else if (st.q)
      collisions(s, {*st.q, q1});
    else
      collisions(s, {q1});
    return q1;
  }

  // The straight move collides and may be planned: it passes when OMPL finds a path.
  void planned(const Step& s, const Joints& q0, const Joints& q1) {
    const PlanResult r = plan_joint_path(q0, q1, planning_checks(checker_), plan_options_for(checker_, options_.planning));
    result_.samples += static_cast<int>(r.clearance_checks);
    if (r.ok())
      ++result_.planned;
    else
      report(s, "the straight joint move collides and planning found no path: " + r.reason);
  }

  // A straight flange line to `target` (movel, movetopose).
  std::optional<Joints> linear_move(const Step& s, const Pose& target, const PathState& st) {
    const Eigen::Isometry3d goal = to_isometry(target);
    if (!st.q) {  // unknown start: only the target
      const auto q = ur5::closest_solution(goal, Joints::Zero(), options_.limits);
      if (!q) {
        report(s, "pose out of reach: no IK solution within the joint limits");
        return std::nullopt;
      }
      collisions(s, {*q});
      return q;
    }
    const Eigen::Isometry3d start = ur5::forward(*st.q);
    const Eigen::Quaterniond r0(start.linear()), r1(goal.linear());
    const double length = (goal.translation() - start.translation()).norm();
    const double angle = r0.angularDistance(r1);
    const std::size_t n = std::clamp<std::size_t>(
        static_cast<std::size_t>(std::ceil(std::max(length / kLinearStep, angle / kAngularStep))), 1, kMaxLinearSamples);
    std::vector<Joints> path{*st.q};
    ur5::RegularizedIkOptions ik;
    ik.lambda = 1e-6;
    const double speed = std::clamp(st.speed * options_.speed_scale, 1e-6, 1.0);
    // Time per sample at the commanded linear speed (the backend's own profile may be slower).
    const double dt = length > 1e-9 ? (length / static_cast<double>(n)) / (speed * options_.linear_velocity) : 0.0;
    for (std::size_t k = 1; k <= n; ++k) {
      const double f = static_cast<double>(k) / static_cast<double>(n);
      Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
      pose.linear() = r0.slerp(f, r1).toRotationMatrix();
      pose.translation() = start.translation() + f * (goal.translation() - start.translation());
      const auto r = ur5::regularized_ik(pose, path.back(), ik);
      if (!r.converged) {
        report(s, "pose out of reach: the line leaves the workspace at " + percent(f) + " of the segment");
        return std::nullopt;
      }
      if (!options_.limits.contains(r.q)) {
        report(s, "the line crosses a joint limit at " + percent(f) + " of the segment");
        return std::nullopt;
      }
      const Joints dq = r.q - path.back();
      if (dq.cwiseAbs().maxCoeff() > kBranchJump) {
        report(s, "the line passes a singularity at " + percent(f) + " of the segment");
        return std::nullopt;
      }
      if (dt > 0.0)
        for (int j = 0; j < 6; ++j)
          if (std::abs(dq[j]) / dt > options_.limits.max_velocity[j] * 1.0001) {
            report(s, "at speed " + metres(speed) + " the line needs joint " + std::to_string(j + 1) + " at " +
                          metres(std::abs(dq[j]) / dt) + " rad/s, above its limit " +
                          metres(options_.limits.max_velocity[j]) + " rad/s, at " + percent(f) + " of the segment");
            return std::nullopt;
          }
      path.push_back(r.q);
    }
    collisions(s, path);
    return path.back();
  }

  // A template check's {key} token: the position is chosen at run time.
  static bool unresolved(const std::string& name) { return name.find('{') != std::string::npos; }

  template <class Op>
  std::optional<Joints> motion(const Step& s, const Op& op, const PathState& st) {
    if constexpr (std::is_same_v<Op, MoveJoints>) {
      return joint_move(s, op.target, st, op.plan);
    } else if constexpr (std::is_same_v<Op, MoveNamedJoints>) {
      if (unresolved(op.name)) return std::nullopt;
      const auto q = joints_of(op.name, st.q);
      if (!q) {
        report(s, positions_.contains(op.name) ? "pose of '" + op.name + "' out of reach: no IK solution within the joint limits"
                                               : "unknown named position '" + op.name + "'");
        return std::nullopt;
      }
      return joint_move(s, *q, st, op.plan);
    } else if constexpr (std::is_same_v<Op, MovePose>) {
      return linear_move(s, op.target, st);
    } else if constexpr (std::is_same_v<Op, MoveNamedPose>) {
      if (unresolved(op.name)) return std::nullopt;
      const NamedPosition* p = positions_.find(op.name);
      if (!p) {
        report(s, "unknown named position '" + op.name + "'");
        return std::nullopt;
      }
      return linear_move(s, positions_.pose_of(*p), st);
    } else {  // MoveRelative
      if (unresolved(op.reference)) return std::nullopt;
      const NamedPosition* p = positions_.find(op.reference);
      const auto q_ref = joints_of(op.reference, st.q);
      if (!p || !q_ref) {
        report(s, "no reference configuration for '" + op.reference + "'");
        return std::nullopt;
      }
      Eigen::Isometry3d target = to_isometry(positions_.pose_of(*p));
      target.translation() += op.offset;
      const auto r = ur5::regularized_ik(target, *q_ref);
      if (!r.converged) {
        report(s, "target out of reach on the reference's IK branch");
        return std::nullopt;
      }
      return joint_move(s, r.q, st);
    }
  }

  const Program& program_;
  const NamedPositions& positions_;
  CollisionChecker& checker_;
  const MotionCheckOptions& options_;
  std::vector<int> segment_;
  std::set<std::string> seen_;
  MotionCheckResult result_;
};

}  // namespace

MotionCheckResult check_motions(const Program& program, const NamedPositions& positions, CollisionChecker& checker,
                                const MotionCheckOptions& options) {
  return Checker(program, positions, checker, options).run();
}

std::vector<Diagnostic> check_named_positions(const NamedPositions& positions, const CollisionChecker& checker,
                                              const std::string& file, const JointLimits& limits) {
  std::vector<Diagnostic> out;
  for (const auto& [name, p] : positions.entries()) {
    const std::string ptr = "/positions/" + name;
    std::optional<Joints> q = p.joints;
    if (!q && p.pose) {
      q = ur5::closest_solution(to_isometry(*p.pose), Joints::Zero(), limits);
      if (!q) {
        out.push_back(Diagnostic{file, ptr + "/pose", 0, 0, "pose out of reach: no IK solution within the joint limits"});
        continue;
      }
    }
    if (!q) continue;
    if (!limits.contains(*q)) {
      out.push_back(Diagnostic{file, ptr + "/joints", 0, 0, "joint value outside the joint limits"});
      continue;
    }
    const CollisionReport r = checker.check(*q);
    if (r.collides)
      out.push_back(Diagnostic{file, ptr, 0, 0,
                               "'" + name + "': " + r.body_a + " collides with " + r.body_b + " (clearance " +
                                   metres(r.clearance) + " m)"});
  }
  return out;
}

}  // namespace aura::action
