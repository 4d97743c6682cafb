// aura/action/motion_check.hpp -- every motion of a parsed Program checked before it runs
// (docs/robot.md, "Collision checking"; issue #20).
//
// check_motions() follows the program the way the interpreter would run it -- set_speed,
// the gripper, if/elif/else on the gripper state and near(NAME) (both branches when a
// condition cannot be known) -- and checks each motion (movej, movetojoint, movel,
// movetopose, moverelative; "segment k" is the k-th motion instruction of the flattened
// program, counted from 1):
//   - reach: the target has an IK solution within the joint limits (movel: every pose
//     sampled along the line, every 1 cm / 0.05 rad, solved by the regularized IK seeded at
//     the previous sample; a jump of more than 0.3 rad between samples is a singularity);
//   - joint position limits of the target and of every sampled configuration;
//   - joint velocity: movel moves the flange at speed * linear_velocity; the joint
//     velocity this needs along the sampled path must stay within max_velocity (joint
//     moves are timed by the backend within speed * max_velocity, so always do);
//   - collisions along the path (CollisionChecker::check_path): self collision, the scene,
//     and the held object, attached (held_when_closed) while the gripper is closed.
// The first motion starts at options.start; without one only its target is checked.
// Each problem is one Diagnostic at the instruction's file:line:column:
//   "program P, segment 3 (movel(shelf_pick)): forearm collides with shelf (clearance
//    -0.012 m) at 40% of the segment"
// `checker`'s held object is changed while checking and restored before returning.
#pragma once

#include <optional>
#include <vector>

#include "aura/action/collision.hpp"
#include "aura/action/motion_plan.hpp"
#include "aura/action/named_positions.hpp"
#include "aura/action/program.hpp"
#include "aura/json/diagnostic.hpp"

namespace aura::action {

struct MotionCheckOptions {
  JointLimits limits = JointLimits::ur5();
  std::optional<Joints> start;      // the arm before the program; nullopt = unknown
  double start_gripper = 0.0;       // 0 open .. 1 closed
  std::optional<HeldObject> held_when_closed;
  double gripper_closed_threshold = 0.5;
  double speed_scale = 1.0;         // as InterpreterOptions::speed_scale
  double linear_velocity = 0.25;    // m/s at speed 1 (SimConfig::linear_velocity)
  std::size_t max_paths = 256;      // branch combinations followed at most
  // Planning (motion_plan.hpp): a joint move whose straight segment collides, from a known
  // start, is planned with OMPL when it says plan=true, or says nothing and plan_by_default;
  // it passes when a path is found, else the problem says why none was.
  bool plan_by_default = false;
  PlanOptions planning;
};

struct MotionCheckResult {
  std::vector<Diagnostic> diagnostics;
  int motions = 0;      // motion instructions checked (over all paths)
  int samples = 0;      // collision queries made
  double min_clearance = 0.0;  // m, least clearance over every checked motion (+inf if none)
  int planned = 0;      // joint moves planned round an obstacle (a path was found)
};

MotionCheckResult check_motions(const Program& program, const NamedPositions& positions, CollisionChecker& checker,
                                const MotionCheckOptions& options = {});

// Every named position with joints (or an IK solution of its pose) against the joint
// limits and the scene: Diagnostics at `file`, pointer /positions/NAME.
std::vector<Diagnostic> check_named_positions(const NamedPositions& positions, const CollisionChecker& checker,
                                              const std::string& file, const JointLimits& limits = JointLimits::ur5());

}  // namespace aura::action
