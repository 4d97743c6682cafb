// robot_planning.hpp -- the twin robot's joint moves through the task's collision scene
// (private to robot.cpp): a move whose straight segment collides and that may be planned
// (plan=true, or the prog executor's "planning": {"default": true}) takes the OMPL path,
// as the prog executor's arm does (same scene, same planning settings and seed); the path's
// fingertip polyline is kept for the renderer while the run lasts. A move that cannot be
// planned goes straight: the twin mirrors the executor, which is the one that refuses.
#pragma once

#include <functional>
#include <memory>
#include <vector>

#include <Eigen/Dense>

#include "aura/action/interpreter.hpp"
#include "aura/action/motion_guard.hpp"
#include "aura/action/task_motion_check.hpp"
#include "aura/task/task.hpp"

namespace aura::twin::detail {

class TwinPlanning {
 public:
  // No collision scene (or a malformed one, which --check reports): no guard.
  TwinPlanning(const task::Task& task, const action::NamedPositions& positions);
  ~TwinPlanning();

  // The interpreter's guard (unset without a scene); its planned paths land in path(). The
  // held object is attached while `gripper_closed()` says so, as the executor attaches it.
  action::JointMoveGuard guard(std::function<bool()> gripper_closed);
  // The fingertip points (base frame) along the last planned path, sampled every few
  // centimetres; empty when nothing was planned since clear().
  const std::vector<Eigen::Vector3d>& path() const { return path_; }
  void clear() { path_.clear(); }

 private:
  std::unique_ptr<action::TaskMotionChecker> motions_;
  action::MotionGuardOptions options_;
  std::vector<Eigen::Vector3d> path_;
};

// Fingertip points along the joint-space polyline `waypoints`, `per_segment` samples a piece.
std::vector<Eigen::Vector3d> fingertip_polyline(const std::vector<action::Joints>& waypoints, double tool_length,
                                                int per_segment = 16);

}  // namespace aura::twin::detail
