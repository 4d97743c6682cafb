// Task configuration costs: loading + validating tasks/hand_layup (target < 10 ms), the
// expression language, and what the engine does per tick (evaluate every precondition).
#include <benchmark/benchmark.h>

#include <filesystem>

#include "aura/task/loader.hpp"

namespace {

const std::filesystem::path kTasks = std::filesystem::path(AURA_SOURCE_DIR) / "tasks";

void BM_LoadHandLayup(benchmark::State& state) {
  for (auto _ : state) {
    aura::task::Task task = aura::task::load_task(kTasks / "hand_layup");
    benchmark::DoNotOptimize(task.skills.data());
  }
}
BENCHMARK(BM_LoadHandLayup)->Unit(benchmark::kMillisecond);

void BM_LoadTeaPreparationYaml(benchmark::State& state) {
  for (auto _ : state) {
    aura::task::Task task = aura::task::load_task(kTasks / "tea_preparation");
    benchmark::DoNotOptimize(task.skills.data());
  }
}
BENCHMARK(BM_LoadTeaPreparationYaml)->Unit(benchmark::kMillisecond);

void BM_ParseAndBindExpression(benchmark::State& state) {
  const aura::task::Task task = aura::task::load_task(kTasks / "hand_layup");
  const aura::task::TaskFieldTypes types(task);
  for (auto _ : state) {
    aura::task::Expression e = aura::task::Expression::parse(
        "layers_resined >= 4 and consolidated == false and roller.location in [storage_area, workplace]");
    benchmark::DoNotOptimize(e.bind(types));
  }
}
BENCHMARK(BM_ParseAndBindExpression);

// One behaviour-tree tick's worth of precondition checks over the whole catalog.
void BM_EvaluateAllPreconditions(benchmark::State& state) {
  const aura::task::Task task = aura::task::load_task(kTasks / "hand_layup");
  aura::task::MapResolver world;
  for (const auto& [field, value] : task.initial_fields()) world.set(field, value);
  for (auto _ : state) {
    int holding = 0;
    for (const aura::task::Skill& skill : task.skills) holding += skill.preconditions.holds(world) ? 1 : 0;
    benchmark::DoNotOptimize(holding);
  }
}
BENCHMARK(BM_EvaluateAllPreconditions);

void BM_DagToDot(benchmark::State& state) {
  const aura::task::Task task = aura::task::load_task(kTasks / "hand_layup");
  for (auto _ : state) benchmark::DoNotOptimize(aura::task::dag_to_dot(task));
}
BENCHMARK(BM_DagToDot);

}  // namespace
