// Target (issue #20): checking one shipped program < 5 ms -- every motion of
// cuboid_sorting's pick_and_place_item(red_cuboid_1, red_zone) (through transfer.prog) against
// the scene derived from the twin's regions, from home: reach, limits, movel joint velocity
// and collisions along each segment at 1 cm resolution. Also one configuration's query and
// the scene's construction.
#include <benchmark/benchmark.h>

#include <filesystem>

#include "aura/action/program.hpp"
#include "aura/action/task_motion_check.hpp"

using namespace aura::action;

namespace {

const std::filesystem::path kTask = std::filesystem::path(AURA_SOURCE_DIR) / "tasks/cuboid_sorting";

struct Fixture {
  NamedPositions positions = NamedPositions::load(kTask / "named_positions.json");
  Program program;
  Fixture() {
    ParseOptions options;
    options.positions = &positions;
    options.parameters = std::map<std::string, std::string>{{"item", "red_cuboid_1"}, {"destination", "red_zone"}};
    program = *load_program(kTask / "programs/pick_and_place_item.prog", options).program;
  }
};

void BM_CheckShippedProgram(benchmark::State& state) {
  Fixture f;
  TaskMotionChecker checker(kTask, f.positions);
  const Joints home = *f.positions.find("home")->joints;
  int samples = 0;
  for (auto _ : state) {
    const MotionCheckResult r = checker.check(f.program, home);
    if (!r.diagnostics.empty()) state.SkipWithError("the shipped program failed its check");
    samples = r.samples;
    benchmark::DoNotOptimize(r.min_clearance);
  }
  state.counters["collision_samples"] = samples;
}
BENCHMARK(BM_CheckShippedProgram)->Unit(benchmark::kMillisecond);

void BM_CheckOneConfiguration(benchmark::State& state) {
  Fixture f;
  TaskMotionChecker checker(kTask, f.positions);
  const Joints q = *f.positions.find("red_cuboid_1_table")->joints;
  for (auto _ : state) benchmark::DoNotOptimize(checker.checker().check(q).clearance);
}
BENCHMARK(BM_CheckOneConfiguration)->Unit(benchmark::kMicrosecond);

void BM_BuildTaskScene(benchmark::State& state) {
  Fixture f;
  for (auto _ : state) {
    TaskMotionChecker checker(kTask, f.positions);
    benchmark::DoNotOptimize(&checker);
  }
}
BENCHMARK(BM_BuildTaskScene)->Unit(benchmark::kMicrosecond);

}  // namespace
