// The framework's own cost per cycle: 6 no-op monitors on the hand-layup world model, fed
// by a generated 640x480 pattern (decoding is not the framework's cost). Reports the
// median and p99 of the runtime's per-cycle timing (summary.json "timing.cycle_us").
// BM_SafetyStop adds a monitor that raises a robot fault once a second and reports the
// evidence -> stop latency of hand layup's robot_fault rule (summary.json safety and
// timing.safety), in cycles and in microseconds.
#include <benchmark/benchmark.h>

#include "aura/plugin/registry.hpp"
#include "aura/runtime/runtime.hpp"
#include "aura/task/loader.hpp"

namespace {

aura::task::Task bench_task(bool with_fault = false) {
  aura::task::Task task = aura::task::load_task(AURA_SOURCE_DIR "/tasks/hand_layup");
  task.profile.workflow.monitors.clear();
  for (int i = 0; i < 6; ++i) {
    aura::task::PluginUse use;
    use.kind = aura::task::Kind::monitor;
    use.name = "noop" + std::to_string(i);
    use.plugin = "bench_noop";
    task.profile.workflow.monitors.push_back(use);
  }
  if (with_fault) {
    aura::task::PluginUse fault;
    fault.kind = aura::task::Kind::monitor;
    fault.name = fault.plugin = "bench_fault";
    task.profile.workflow.monitors.push_back(fault);
  }
  // Only the cycle: no engine, no executor (and so no skills to dispatch).
  task.profile.workflow.decision_engine.reset();
  task.profile.workflow.skill_executors.clear();
  task.skills.clear();
  return task;
}

// 3,000 cycles of the pattern through `task`; the run's summary.json.
nlohmann::json run_summary(const aura::task::Task& task) {
  aura::plugin::Registry registry(aura::plugin::SearchPath::standard(std::nullopt, {BENCH_PLUGIN_DIR}, "", {}));
  aura::runtime::RunOptions options;
  options.source = "pattern:640x480@30";
  options.max_cycles = 3000;
  aura::runtime::Runtime runtime(task, options, registry);
  return runtime.run().summary;
}

void BM_CycleSixNoopMonitors(benchmark::State& state) {
  const aura::task::Task task = bench_task();
  nlohmann::json summary;
  for (auto _ : state) summary = run_summary(task);
  state.counters["cycle_p50_us"] = summary["timing"]["cycle_us"]["p50"].get<double>();
  state.counters["cycle_p99_us"] = summary["timing"]["cycle_us"]["p99"].get<double>();
}
BENCHMARK(BM_CycleSixNoopMonitors)->Unit(benchmark::kMillisecond)->Iterations(1);

void BM_SafetyStop(benchmark::State& state) {
  const aura::task::Task task = bench_task(true);
  nlohmann::json summary;
  for (auto _ : state) summary = run_summary(task);
  state.counters["stops"] = static_cast<double>(summary["safety"]["stops"].size());
  state.counters["stop_cycles_median"] = summary["safety"]["latency"]["cycles"]["median"].get<double>();
  state.counters["stop_cycles_max"] = summary["safety"]["latency"]["cycles"]["max"].get<double>();
  state.counters["stop_us_median"] = summary["timing"]["safety"]["stop_latency_ms"]["median"].get<double>() * 1e3;
  state.counters["stop_us_max"] = summary["timing"]["safety"]["stop_latency_ms"]["max"].get<double>() * 1e3;
  state.counters["cycle_p50_us"] = summary["timing"]["cycle_us"]["p50"].get<double>();
  state.counters["cycle_p99_us"] = summary["timing"]["cycle_us"]["p99"].get<double>();
}
BENCHMARK(BM_SafetyStop)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
