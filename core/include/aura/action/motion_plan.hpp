// aura/action/motion_plan.hpp -- joint-space motion planning around obstacles with OMPL.
//
// plan_joint_path(q0, q1, checks, options) plans a collision-free path for the UR5 in its
// 6-D joint space: OMPL's RRTConnect within `time_limit_s`, then a bounded, seeded
// shortcutting (reduceVertices, shortcutPath, collapseCloseVertices, repeated until nothing
// shortens). The result is the path's waypoints, q0 first and q1 last, or a reason.
//
// The space: each joint within `limits`, and within [min(q0,q1) - span, max(q0,q1) + span]
// with span = `span_rad` (the arm does not wander a full turn away to get round a box).
//
// Validity is the caller's: `checks.clearance(q)` is the distance in metres from the arm
// (tool and held object included) to the nearest collision at q, negative inside one; a
// configuration is valid when it is >= `options.margin`. A motion between two states is
// the joint-space straight line, checked by stepping so that no point of the arm moves
// more than `resolution` metres between checked states (the same bound as
// CollisionChecker::check_segment: sum_j L_j |dq_j| with L_j the arm's reach beyond joint
// j, see joint_reach), except that where a state's clearance c exceeds the margin the next
// state may be (c - margin) / 2 of motion away (conservative advancement: no pair of
// bodies can close that gap in between). The true clearance along every planned segment
// is then at least margin - resolution / 2.
//
// Determinism: every random number OMPL draws (sampler, RRTConnect, simplifier) comes from
// generators seeded from `seed`, and simplification is bounded by counts, not time; the
// same inputs and seed give the same waypoints, as long as RRTConnect finds its path
// within the time limit (a plan cut by the clock fails, which is reported).
//
// Thread-safe for concurrent calls when the callbacks are (OMPL's log output is routed to
// spdlog once per process: warnings and errors as warnings, the rest at debug).
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "aura/action/arm_model.hpp"
#include "aura/action/kinematics.hpp"

namespace aura::action {

struct PlanningChecks {
  // Required: metres to the nearest collision (negative: penetration; +inf: nothing near).
  std::function<double(const Joints&)> clearance;
  // Optional: what collides at q (e.g. "tool vs shelf at -0.012 m"), for failure reasons.
  std::function<std::string(const Joints&)> describe;
};

struct PlanOptions {
  JointLimits limits = JointLimits::ur5();
  ToolVolume tool;              // for the reach bounds L_j
  double held_reach = 0.0;      // m beyond the tool tip a held object reaches (0: none)
  double margin = 0.0;          // m: a state is valid when clearance >= margin
  double resolution = 0.01;     // m: largest arm-point motion between checked states
  double time_limit_s = 1.0;    // RRTConnect's budget; simplification is bounded apart
  std::uint32_t seed = 1;       // seeds every OMPL generator of this plan
  double span_rad = 3.14159265358979323846;  // how far beyond q0/q1 each joint may go
  double range_rad = 0.0;       // RRTConnect's step; 0: OMPL's default (0.2 x space extent)
  int simplify_rounds = 5;      // at most this many shortcutting rounds
};

struct PlanResult {
  std::vector<Joints> waypoints;  // q0 ... q1; empty when no path
  std::string reason;             // why there is no path (empty on success)
  double planning_time_s = 0.0;   // RRTConnect
  double simplify_time_s = 0.0;
  std::size_t raw_waypoints = 0;  // before simplification
  std::size_t clearance_checks = 0;  // calls of checks.clearance
  double length_rad = 0.0;        // sum of the segments' joint-space (L2) lengths

  bool ok() const { return !waypoints.empty(); }
};

PlanResult plan_joint_path(const Joints& q0, const Joints& q1, const PlanningChecks& checks,
                           const PlanOptions& options = {});

// L_j: a bound on the distance from joint j's axis to any point of the arm it moves (link
// chain lengths, the shoulder offset, the tool, held_reach and the largest body radius).
Joints joint_reach(const ToolVolume& tool, double held_reach = 0.0);

// Checks the straight joint-space segment a -> b as the planner does (conservative
// advancement at `options.resolution`). Returns true when every checked state is valid;
// `checks_made`, when given, counts the clearance calls.
bool segment_valid(const Joints& a, const Joints& b, const PlanningChecks& checks,
                   const PlanOptions& options, std::size_t* checks_made = nullptr);

}  // namespace aura::action
