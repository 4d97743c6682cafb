// aura/action/motion_guard.hpp -- what a program's joint-space moves run: the straight
// move when it is collision-free, else an OMPL path around the obstacles when planning is
// allowed, else a refusal before the arm moves.
//
// make_motion_guard(checker, options) returns the interpreter's JointMoveGuard
// (interpreter.hpp). For each movej / movetojoint / moverelative it checks the straight
// joint-space segment from the current joints with `checker` (CollisionChecker::
// check_segment). When the segment collides:
//   - planning allowed (the instruction's plan=true, or no plan= and options.plan_by_default):
//     plan_joint_path() with the checker's clearance as the validity; the path's waypoints
//     after the start are what the interpreter runs, and the path is logged (spdlog info)
//     and kept in the step's ProgramEvent;
//   - otherwise, or when no path is found: the step fails with the bodies, the clearance,
//     where on the segment it is, and (planning) why no path was found.
// The planner's margin and resolution are the checker's (CollisionOptions), so a planned
// segment meets the same bound as a checked one.
#pragma once

#include <functional>
#include <memory>

#include "aura/action/collision.hpp"
#include "aura/action/interpreter.hpp"
#include "aura/action/motion_plan.hpp"

namespace aura::action {

struct MotionGuardOptions {
  bool plan_by_default = false;  // a joint move with no plan= argument may be planned
  PlanOptions plan;              // limits, time limit, seed; margin/resolution/tool: the checker's
};

// The planner's view of a checker: clearance(q) and a description of what collides.
PlanningChecks planning_checks(const CollisionChecker& checker);

// The checker's margin, resolution, tool and held object copied into `plan`.
PlanOptions plan_options_for(const CollisionChecker& checker, PlanOptions plan);

// `checker` is asked for the checker of each move (so a caller can attach the held object
// as the gripper is then); what it returns must stay valid until the move is decided.
JointMoveGuard make_motion_guard(std::function<const CollisionChecker&()> checker, MotionGuardOptions options);
JointMoveGuard make_motion_guard(std::shared_ptr<const CollisionChecker> checker, MotionGuardOptions options);

}  // namespace aura::action
