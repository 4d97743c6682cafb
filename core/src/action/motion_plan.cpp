// Joint-space planning with OMPL (aura/action/motion_plan.hpp): RRTConnect, seeded
// shortcutting, and a motion validator that steps by the arm's swept distance.
#include "aura/action/motion_plan.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <mutex>
#include <sstream>
#include <string_view>

#include <ompl/base/MotionValidator.h>
#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>
#include <spdlog/spdlog.h>

namespace aura::action {

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace {

// OMPL's console output, routed to spdlog.
class SpdlogOutput final : public ompl::msg::OutputHandler {
 public:
  void log(const std::string& text, ompl::msg::LogLevel level, const char*, int) override {
    if (level >= ompl::msg::LOG_WARN)
      spdlog::warn("ompl: {}", text);
    else
      spdlog::debug("ompl: {}", text);
  }
};

void route_ompl_output() {
  static std::once_flag once;
  static SpdlogOutput output;
  std::call_once(once, [] {
    ompl::msg::useOutputHandler(&output);
    ompl::msg::setLogLevel(ompl::msg::LOG_INFO);
  });
}

// Every generator OMPL uses in a plan gets a seed derived from the plan's seed.
class SeededSampler final : public ob::RealVectorStateSampler {
 public:
  SeededSampler(const ob::StateSpace* space, std::uint32_t seed) : ob::RealVectorStateSampler(space) {
    rng_.setLocalSeed(seed);
  }
};

class SeededRrtConnect final : public og::RRTConnect {
 public:
  SeededRrtConnect(const ob::SpaceInformationPtr& si, std::uint32_t seed) : og::RRTConnect(si) { rng_.setLocalSeed(seed); }
};

class SeededSimplifier final : public og::PathSimplifier {
 public:
  SeededSimplifier(const ob::SpaceInformationPtr& si, std::uint32_t seed) : og::PathSimplifier(si) { rng_.setLocalSeed(seed); }
};

Joints to_joints(const ob::State* s) {
  const auto* v = s->as<ob::RealVectorStateSpace::StateType>();
  Joints q;
  for (int i = 0; i < 6; ++i) q[i] = v->values[i];
  return q;
}

// The segment walk shared by the motion validator and segment_valid().
struct Walker {
  const PlanningChecks& checks;
  const PlanOptions& options;
  Joints reach;
  std::size_t* count;

  double clearance(const Joints& q) const {
    ++*count;
    return checks.clearance(q);
  }
  bool valid(const Joints& q) const { return clearance(q) >= options.margin; }  // NaN: invalid

  // a -> b; on failure `last_valid_t` is the fraction of the last state found valid.
  bool walk(const Joints& a, const Joints& b, double* last_valid_t = nullptr) const {
    const Joints d = b - a;
    const double sweep = d.cwiseAbs().cwiseProduct(reach).sum();  // m, bound on any point's motion
    double t = 0.0, last = 0.0;
    for (;;) {
      const double c = clearance(t >= 1.0 ? b : Joints(a + t * d));
      if (!(c >= options.margin)) {
        if (last_valid_t) *last_valid_t = last;
        return false;
      }
      last = t;
      if (t >= 1.0 || sweep <= 0.0) return true;
      const double step = std::max(options.resolution, (c - options.margin) / 2.0);
      t = std::min(1.0, t + step / sweep);
    }
  }
};

class AdvancingValidator final : public ob::MotionValidator {
 public:
  AdvancingValidator(const ob::SpaceInformationPtr& si, const Walker& walker) : ob::MotionValidator(si), walker_(walker) {}

  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    const bool ok = walker_.walk(to_joints(s1), to_joints(s2));
    ok ? ++valid_ : ++invalid_;
    return ok;
  }

  bool checkMotion(const ob::State* s1, const ob::State* s2, std::pair<ob::State*, double>& last_valid) const override {
    double t = 0.0;
    const bool ok = walker_.walk(to_joints(s1), to_joints(s2), &t);
    if (!ok) {
      if (last_valid.first) si_->getStateSpace()->interpolate(s1, s2, t, last_valid.first);
      last_valid.second = t;
    }
    ok ? ++valid_ : ++invalid_;
    return ok;
  }

 private:
  const Walker& walker_;
};

std::string joints_text(const Joints& q) {
  std::ostringstream o;
  o.precision(4);
  o << '[';
  for (int i = 0; i < 6; ++i) o << (i ? ", " : "") << q[i];
  o << ']';
  return o.str();
}

std::string why_invalid(const char* which, const Joints& q, const PlanningChecks& checks) {
  std::string r(which);
  r += " configuration ";
  r += joints_text(q);
  r += " collides";
  if (checks.describe) {
    r += " (";
    r += checks.describe(q);
    r += ")";
  }
  r += which == std::string_view("the goal") ? "; no collision-free path can end there" : "; no collision-free path can start there";
  return r;
}

std::string outside_limits(const char* which, const Joints& q, const JointLimits& limits) {
  for (int j = 0; j < 6; ++j)
    if (!(q[j] >= limits.lower[j] && q[j] <= limits.upper[j]))
      return std::string(which) + " joint " + std::to_string(j + 1) + " at " + std::to_string(q[j]) +
             " rad is outside its limits [" + std::to_string(limits.lower[j]) + ", " + std::to_string(limits.upper[j]) + "]";
  return {};
}

double path_length(const std::vector<Joints>& w) {
  double l = 0.0;
  for (std::size_t i = 1; i < w.size(); ++i) l += (w[i] - w[i - 1]).norm();
  return l;
}

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Shortcuts `path` in bounded rounds (deterministic: counts, not time, bound the work).
void simplify(og::PathGeometric& path, const ob::SpaceInformationPtr& si, const PlanOptions& options) {
  SeededSimplifier simplifier(si, options.seed ^ 0x5eed5eedU);
  for (int round = 0; round < options.simplify_rounds; ++round) {
    const std::size_t before = path.getStateCount();
    const double length = path.length();
    bool changed = simplifier.reduceVertices(path);
    changed |= simplifier.shortcutPath(path);
    changed |= simplifier.collapseCloseVertices(path);
    // Stop when a round no longer removes a waypoint or 1 % of the length.
    if (!changed || (path.getStateCount() == before && path.length() > 0.99 * length)) break;
  }
}

// The joint box (limits, and span round q0/q1), its seeded sampler and the validators.
ob::SpaceInformationPtr space_information(const Joints& q0, const Joints& q1, const PlanOptions& options,
                                          const Walker& walker) {
  auto space = std::make_shared<ob::RealVectorStateSpace>(6);
  ob::RealVectorBounds bounds(6);
  for (int j = 0; j < 6; ++j) {
    bounds.setLow(static_cast<unsigned>(j), std::max(options.limits.lower[j], std::min(q0[j], q1[j]) - options.span_rad));
    bounds.setHigh(static_cast<unsigned>(j), std::min(options.limits.upper[j], std::max(q0[j], q1[j]) + options.span_rad));
  }
  space->setBounds(bounds);
  auto samplers = std::make_shared<std::atomic<std::uint32_t>>(0);
  const std::uint32_t seed = options.seed;
  space->setStateSamplerAllocator([seed, samplers](const ob::StateSpace* s) -> ob::StateSamplerPtr {
    return std::make_shared<SeededSampler>(s, seed + 7919U * (*samplers)++);
  });
  auto si = std::make_shared<ob::SpaceInformation>(space);
  si->setStateValidityChecker([&walker](const ob::State* s) { return walker.valid(to_joints(s)); });
  si->setMotionValidator(std::make_shared<AdvancingValidator>(si, walker));
  si->setup();
  return si;
}

}  // namespace

Joints joint_reach(const ToolVolume& tool, double held_reach) {
  constexpr double kShoulderOffset = 0.13585;  // arm_model.cpp's sideways offsets, at most this
  constexpr double kMaxRadius = 0.075;         // the largest arm body radius
  const double tip = tool.length + std::max(held_reach, 0.0) + std::max(kMaxRadius, tool.radius);
  const double wrist = ur5::d4 + ur5::d5 + ur5::d6;
  Joints r;
  r[0] = kShoulderOffset + std::abs(ur5::a2) + std::abs(ur5::a3) + wrist + tip;
  r[1] = r[0];
  r[2] = kShoulderOffset + std::abs(ur5::a3) + wrist + tip;
  r[3] = kShoulderOffset + wrist + tip;
  r[4] = ur5::d5 + ur5::d6 + tip;
  r[5] = ur5::d6 + tip;
  return r;
}

bool segment_valid(const Joints& a, const Joints& b, const PlanningChecks& checks, const PlanOptions& options,
                   std::size_t* checks_made) {
  std::size_t count = 0;
  const Walker walker{checks, options, joint_reach(options.tool, options.held_reach), &count};
  const bool ok = walker.walk(a, b);
  if (checks_made) *checks_made = count;
  return ok;
}

PlanResult plan_joint_path(const Joints& q0, const Joints& q1, const PlanningChecks& checks, const PlanOptions& options) {
  PlanResult result;
  if (!checks.clearance) {
    result.reason = "no clearance check was given to the planner";
    return result;
  }
  for (const auto& [which, q] : {std::pair{"the start", &q0}, std::pair{"the goal", &q1}}) {
    if (const std::string why = outside_limits(which, *q, options.limits); !why.empty()) {
      result.reason = why;
      return result;
    }
  }
  const Walker walker{checks, options, joint_reach(options.tool, options.held_reach), &result.clearance_checks};
  if (!walker.valid(q0)) result.reason = why_invalid("the start", q0, checks);
  else if (!walker.valid(q1)) result.reason = why_invalid("the goal", q1, checks);
  if (!result.reason.empty()) return result;
  const auto t0 = Clock::now();
  if (walker.walk(q0, q1)) {  // the straight move is free: nothing to plan
    result.waypoints = {q0, q1};
    result.raw_waypoints = 2;
    result.length_rad = path_length(result.waypoints);
    result.planning_time_s = seconds_since(t0);
    return result;
  }

  route_ompl_output();
  const ob::SpaceInformationPtr si = space_information(q0, q1, options, walker);
  const ob::StateSpacePtr& space = si->getStateSpace();
  const std::uint32_t seed = options.seed;
  ob::ScopedState<> start(space), goal(space);
  for (int j = 0; j < 6; ++j) {
    start[static_cast<unsigned>(j)] = q0[j];
    goal[static_cast<unsigned>(j)] = q1[j];
  }
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  pdef->setStartAndGoalStates(start, goal);
  auto planner = std::make_shared<SeededRrtConnect>(si, seed ^ 0x9e3779b9U);
  if (options.range_rad > 0.0) planner->setRange(options.range_rad);
  planner->setProblemDefinition(pdef);
  planner->setup();
  const ob::PlannerStatus status = planner->solve(ob::timedPlannerTerminationCondition(options.time_limit_s));
  result.planning_time_s = seconds_since(t0);
  if (status != ob::PlannerStatus::EXACT_SOLUTION || !pdef->getSolutionPath()) {
    std::ostringstream why;
    why << "no collision-free path found within " << options.time_limit_s << " s (RRTConnect: " << status.asString()
        << ", " << result.clearance_checks << " clearance checks)";
    result.reason = why.str();
    return result;
  }
  auto& path = static_cast<og::PathGeometric&>(*pdef->getSolutionPath());
  result.raw_waypoints = path.getStateCount();
  const auto t1 = Clock::now();
  simplify(path, si, options);
  result.simplify_time_s = seconds_since(t1);

  std::vector<Joints> waypoints;
  waypoints.reserve(path.getStateCount());
  for (std::size_t i = 0; i < path.getStateCount(); ++i) waypoints.push_back(to_joints(path.getState(i)));
  waypoints.front() = q0;  // exactly, not through the state's copy
  waypoints.back() = q1;
  result.length_rad = path_length(waypoints);
  result.waypoints = std::move(waypoints);
  return result;
}

}  // namespace aura::action
