#include "robot_planning.hpp"

#include <spdlog/spdlog.h>

#include "aura/action/kinematics.hpp"

namespace aura::twin::detail {

namespace {

// The prog executor's "planning" settings of the task's profile (validated by its schema).
action::MotionGuardOptions planning_of(const task::Task& task) {
  action::MotionGuardOptions o;
  for (const auto& use : task.profile.workflow.skill_executors) {
    if (use.plugin != "prog" || !use.config.is_object() || !use.config.contains("planning")) continue;
    const nlohmann::json& p = use.config["planning"];
    if (!p.is_object()) continue;
    if (p.contains("default") && p["default"].is_boolean()) o.plan_by_default = p["default"].get<bool>();
    if (p.contains("time_limit_s") && p["time_limit_s"].is_number()) o.plan.time_limit_s = p["time_limit_s"].get<double>();
    if (p.contains("seed") && p["seed"].is_number_unsigned()) o.plan.seed = p["seed"].get<std::uint32_t>();
    if (p.contains("span_rad") && p["span_rad"].is_number()) o.plan.span_rad = p["span_rad"].get<double>();
  }
  return o;
}

}  // namespace

std::vector<Eigen::Vector3d> fingertip_polyline(const std::vector<action::Joints>& waypoints, double tool_length,
                                                int per_segment) {
  std::vector<Eigen::Vector3d> out;
  const Eigen::Vector3d tip(0.0, 0.0, tool_length);
  for (std::size_t i = 0; i < waypoints.size(); ++i) {
    if (i == 0) {
      out.push_back(action::ur5::forward(waypoints[0]) * tip);
      continue;
    }
    for (int k = 1; k <= per_segment; ++k) {
      const double s = static_cast<double>(k) / per_segment;
      out.push_back(action::ur5::forward(waypoints[i - 1] + s * (waypoints[i] - waypoints[i - 1])) * tip);
    }
  }
  return out;
}

TwinPlanning::TwinPlanning(const task::Task& task, const action::NamedPositions& positions) : options_(planning_of(task)) {
  try {
    auto motions = std::make_unique<action::TaskMotionChecker>(task.dir, positions);
    if (motions->source() != "none") motions_ = std::move(motions);
  } catch (const std::exception& e) {
    spdlog::warn("twin robot: no collision scene for planning: {}", e.what());
  }
}

TwinPlanning::~TwinPlanning() = default;

action::JointMoveGuard TwinPlanning::guard(std::function<bool()> gripper_closed) {
  if (!motions_) return {};
  auto planned = action::make_motion_guard(
      [this, gripper_closed = std::move(gripper_closed)]() -> const action::CollisionChecker& {
        action::CollisionChecker& c = motions_->checker();
        const auto& held = motions_->options().held_when_closed;
        const bool closed = held && gripper_closed();
        if (closed != c.scene().held.has_value()) c.set_held(closed ? held : std::nullopt);
        return c;
      },
      options_);
  return [this, planned = std::move(planned)](const action::Step& step, const action::Joints& from,
                                              const action::Joints& to, std::optional<bool> plan) {
    action::JointMove m = planned(step, from, to, plan);
    if (!m.error.empty()) return action::JointMove{{to}, {}, 0.0, {}};
    if (!m.planned_path.empty()) path_ = fingertip_polyline(m.planned_path, motions_->checker().scene().tool.length);
    return m;
  };
}

}  // namespace aura::twin::detail
