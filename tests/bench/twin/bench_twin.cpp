// The twin's cost per frame on tasks/hand_layup: one performer tick (robot program, human,
// events) and one render at the script's 640x360, so a default run's frame budget is known.
#include <benchmark/benchmark.h>

#include <opencv2/core.hpp>

#include "aura/task/loader.hpp"
#include "aura/twin/renderer.hpp"
#include "aura/twin/twin.hpp"

namespace {

const aura::task::Task& task() {
  static const aura::task::Task t = aura::task::load_task(std::string(AURA_SOURCE_DIR) + "/tasks/hand_layup");
  return t;
}

void BM_TwinTick(benchmark::State& state) {
  const auto script = aura::twin::load_script(task());
  aura::twin::TwinOptions options;
  options.robot = aura::twin::RobotMode::expert;
  auto twin = std::make_unique<aura::twin::Twin>(task(), script, options);
  for (auto _ : state) {
    if (twin->finished()) {
      state.PauseTiming();
      twin = std::make_unique<aura::twin::Twin>(task(), script, options);
      state.ResumeTiming();
    }
    benchmark::DoNotOptimize(twin->advance());
  }
}
BENCHMARK(BM_TwinTick);

void BM_TwinRender(benchmark::State& state) {
  const auto script = aura::twin::load_script(task());
  aura::twin::Twin twin(task(), script, {});
  for (int i = 0; i < 150; ++i) twin.advance();  // mid-task: arms and arm in view
  aura::twin::Renderer renderer(twin.script(), twin.render_config());
  cv::Mat frame;
  for (auto _ : state) {
    renderer.render(twin.scene(), frame);
    benchmark::DoNotOptimize(frame.data);
  }
}
BENCHMARK(BM_TwinRender);

}  // namespace
