// Joint moves checked against the collision scene and planned around it (motion_guard.hpp).
#include "aura/action/motion_guard.hpp"

#include <algorithm>
#include <sstream>

#include <spdlog/spdlog.h>

namespace aura::action {

namespace {

std::string metres(double v) {
  std::ostringstream o;
  o.precision(3);
  o << std::fixed << v << " m";
  return o.str();
}

std::string collision_text(const CollisionReport& r) {
  return r.body_a + " vs " + r.body_b + " at clearance " + metres(r.clearance);
}

std::string path_text(const std::vector<Joints>& path) {
  std::ostringstream o;
  o.precision(4);
  for (std::size_t i = 0; i < path.size(); ++i) {
    o << (i ? " -> [" : "[");
    for (int j = 0; j < 6; ++j) o << (j ? ", " : "") << path[i][j];
    o << ']';
  }
  return o.str();
}

}  // namespace

PlanningChecks planning_checks(const CollisionChecker& checker) {
  PlanningChecks c;
  c.clearance = [&checker](const Joints& q) { return checker.check(q).clearance; };
  c.describe = [&checker](const Joints& q) { return collision_text(checker.check(q)); };
  return c;
}

PlanOptions plan_options_for(const CollisionChecker& checker, PlanOptions plan) {
  plan.margin = checker.options().margin;
  plan.resolution = checker.options().resolution;
  plan.tool = checker.scene().tool;
  plan.held_reach = 0.0;
  if (const auto& held = checker.scene().held) plan.held_reach = std::max(0.0, held->offset.norm() + 0.5 * held->size.norm() - plan.tool.length);
  return plan;
}

JointMoveGuard make_motion_guard(std::shared_ptr<const CollisionChecker> checker, MotionGuardOptions options) {
  return make_motion_guard([checker = std::move(checker)]() -> const CollisionChecker& { return *checker; }, std::move(options));
}

JointMoveGuard make_motion_guard(std::function<const CollisionChecker&()> checker_of, MotionGuardOptions options) {
  return [checker_of = std::move(checker_of), options](const Step& step, const Joints& from, const Joints& to,
                                                       std::optional<bool> plan) -> JointMove {
    JointMove move;
    const CollisionChecker* checker = &checker_of();
    const SegmentReport segment = checker->check_segment(from, to);
    if (!segment.collides) {
      move.waypoints = {to};
      return move;
    }
    std::ostringstream where;
    where.precision(2);
    where << "the straight joint move collides: " << collision_text(segment.closest) << ", at " << segment.t
          << " of the segment";
    if (!plan.value_or(options.plan_by_default)) {
      move.error = where.str() + " (planning is off: add plan=true to plan around it)";
      return move;
    }
    const PlanResult r = plan_joint_path(from, to, planning_checks(*checker), plan_options_for(*checker, options.plan));
    if (!r.ok()) {
      move.error = where.str() + "; planning found no path: " + r.reason;
      spdlog::warn("prog: {}:{}: {}: {}", step.file, step.line, step.text, move.error);
      return move;
    }
    spdlog::info("prog: {}:{}: {}: planned around {} ({} waypoints from {}, {:.3f} rad, {:.1f} ms + {:.1f} ms simplify): {}",
                 step.file, step.line, step.text, segment.closest.body_b, r.waypoints.size(), r.raw_waypoints,
                 r.length_rad, r.planning_time_s * 1e3, r.simplify_time_s * 1e3, path_text(r.waypoints));
    move.waypoints.assign(r.waypoints.begin() + 1, r.waypoints.end());
    move.planned_path = r.waypoints;
    move.planning_time_s = r.planning_time_s + r.simplify_time_s;
    return move;
  };
}

}  // namespace aura::action
