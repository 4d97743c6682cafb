// One OMPL plan in the planning test scene (tests/unit/action/motion_plan_scene.hpp): the
// UR5 from q0 to q1 round the pillar, RRTConnect plus shortcutting against the FCL checker.
// Target (issue #20): median < 100 ms. Each iteration plans with a different seed, so the
// median is over the planner's spread, not one lucky path.
#include <benchmark/benchmark.h>

#include <stdexcept>

#include "aura/action/motion_guard.hpp"
#include "aura/action/motion_plan.hpp"
#include "motion_plan_scene.hpp"

using namespace aura::action;

static void BM_PlanAroundPillar(benchmark::State& state) {
  const CollisionChecker checker(test::pillar_scene());
  const PlanningChecks checks = planning_checks(checker);
  PlanOptions options = plan_options_for(checker, {});
  std::uint32_t seed = 1;
  double waypoints = 0, checks_made = 0, raw = 0, rrt_ms = 0, simplify_ms = 0;
  for (auto _ : state) {
    options.seed = seed++;
    const PlanResult r = plan_joint_path(test::pillar_q0(), test::pillar_q1(), checks, options);
    if (!r.ok()) throw std::runtime_error(r.reason);
    waypoints += static_cast<double>(r.waypoints.size());
    raw += static_cast<double>(r.raw_waypoints);
    checks_made += static_cast<double>(r.clearance_checks);
    rrt_ms += r.planning_time_s * 1e3;
    simplify_ms += r.simplify_time_s * 1e3;
    benchmark::DoNotOptimize(r.waypoints.data());
  }
  state.counters["waypoints"] = benchmark::Counter(waypoints, benchmark::Counter::kAvgIterations);
  state.counters["raw_waypoints"] = benchmark::Counter(raw, benchmark::Counter::kAvgIterations);
  state.counters["clearance_checks"] = benchmark::Counter(checks_made, benchmark::Counter::kAvgIterations);
  state.counters["rrt_wall_ms"] = benchmark::Counter(rrt_ms, benchmark::Counter::kAvgIterations);
  state.counters["simplify_wall_ms"] = benchmark::Counter(simplify_ms, benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_PlanAroundPillar)->Unit(benchmark::kMillisecond);

// The checker's cost per configuration in that scene, for reading the figure above.
static void BM_PillarClearance(benchmark::State& state) {
  const CollisionChecker checker(test::pillar_scene());
  Joints q = test::pillar_q0();
  for (auto _ : state) {
    q[0] += 1e-6;
    benchmark::DoNotOptimize(checker.check(q).clearance);
  }
}
BENCHMARK(BM_PillarClearance)->Unit(benchmark::kMicrosecond);
