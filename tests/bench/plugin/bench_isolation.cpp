// The cost of process isolation per on_frame round trip, 640x480 BGR frames.
//
//   BM_OnFrame/in_process       the fixture monitor in the host process (emit_on_frame
//                               false: the call itself, through MonitorInstance).
//   BM_OnFrame/isolated         the same .so in aura-plugin-runner: the frame copied into
//                               the shared memory, the command over the socket, the
//                               runner's call, the result back.
//   BM_OnFrameEmit/...          the same with one evidence patch per frame (emit_on_frame
//                               true): the isolated case adds the service channel's round
//                               trip and a second JSON parse.
//   BM_Status/...               a skill executor's status poll (the runtime makes one a
//                               cycle while a skill runs): the fixture executor.
//   BM_Decide/...               a decision engine's decide on a 16 KB world snapshot (the
//                               fixture engine): the snapshot crosses the socket.
// Real time is what counts (the runner's work is in another process): UseRealTime.
#include <benchmark/benchmark.h>

#include <memory>
#include <string>
#include <vector>

#include "aura/plugin/instance.hpp"
#include "aura/plugin/isolation.hpp"
#include "aura/plugin/library.hpp"

namespace {

using namespace aura::plugin;

const std::string kPlugin = std::string(AURA_BINARY_DIR) + "/fixtures/plugins/aura_fixture_monitor.so";

std::unique_ptr<MonitorInstance> make(bool isolated, bool emit, HostServices& services) {
  const nlohmann::json config = {{"label", "bench"}, {"emit_on_frame", emit}};
  if (!isolated) return std::make_unique<MonitorInstance>(load_plugin_library(kPlugin, "fixture_monitor"), "m", config, services);
  aura::task::Isolation iso;
  iso.process = true;
  auto plugin = load_isolated_plugin(kPlugin, "fixture_monitor", Kind::monitor);
  return std::make_unique<MonitorInstance>(plugin, "m", isolated_config(*plugin, "m", config, iso), services);
}

// An instance of `name` (a fixture of `kind`), in process or isolated.
template <class T>
std::unique_ptr<T> make_kind(const std::string& name, Kind kind, bool isolated, const nlohmann::json& config,
                             HostServices& services) {
  const std::string file = std::string(AURA_BINARY_DIR) + "/fixtures/plugins/aura_" + name + ".so";
  if (!isolated) return std::make_unique<T>(load_plugin_library(file, name), "k", config, services);
  aura::task::Isolation iso;
  iso.process = true;
  auto plugin = load_isolated_plugin(file, name, kind);
  return std::make_unique<T>(plugin, "k", isolated_config(*plugin, "k", config, iso), services);
}

// Counts evidence and drops it (DefaultHostServices would keep every patch).
class CountingServices : public DefaultHostServices {
 public:
  aura_status emit_evidence(const std::string&, nlohmann::json) override {
    ++emitted;
    return AURA_OK;
  }
  std::uint64_t emitted = 0;
};

void run(benchmark::State& state, bool isolated, bool emit) {
  CountingServices services;
  auto monitor = make(isolated, emit, services);
  monitor->start();
  std::vector<std::uint8_t> pixels(640 * 480 * 3, 0x5a);
  FrameView f;
  f.width = 640;
  f.height = 480;
  f.stride = 640 * 3;
  f.stream = "workspace";
  f.data = pixels.data();
  for (auto _ : state) {
    ++f.sequence;
    monitor->on_frame(f);
  }
  monitor->stop();
  if (emit && services.emitted != static_cast<std::uint64_t>(state.iterations()))
    state.SkipWithError("evidence lost");
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(pixels.size()));
}

void BM_OnFrame_in_process(benchmark::State& state) { run(state, false, false); }
void BM_OnFrame_isolated(benchmark::State& state) { run(state, true, false); }
void BM_OnFrameEmit_in_process(benchmark::State& state) { run(state, false, true); }
void BM_OnFrameEmit_isolated(benchmark::State& state) { run(state, true, true); }

void status(benchmark::State& state, bool isolated) {
  DefaultHostServices services;
  auto executor = make_kind<SkillExecutorInstance>("fixture_executor", Kind::skill_executor, isolated,
                                                   nlohmann::json::object(), services);
  const std::uint64_t run = executor->start(R"({"skill": "bench"})");
  for (auto _ : state) benchmark::DoNotOptimize(executor->status(run));
}

void decide(benchmark::State& state, bool isolated) {
  DefaultHostServices services;
  auto engine = make_kind<DecisionEngineInstance>("fixture_engine", Kind::decision_engine, isolated,
                                                  {{"action", "bench"}}, services);
  nlohmann::json world = {{"ready", false}, {"objects", nlohmann::json::object()}};
  for (int i = 0; world.dump().size() < 16 * 1024; ++i)
    world["objects"]["object_" + std::to_string(i)] = {{"location", "shelf"}, {"confidence", 0.9}, {"held", false}};
  const std::string text = world.dump();
  for (auto _ : state) benchmark::DoNotOptimize(engine->decide(text));
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(text.size()));
}

void BM_Status_in_process(benchmark::State& state) { status(state, false); }
void BM_Status_isolated(benchmark::State& state) { status(state, true); }
void BM_Decide_in_process(benchmark::State& state) { decide(state, false); }
void BM_Decide_isolated(benchmark::State& state) { decide(state, true); }

BENCHMARK(BM_OnFrame_in_process)->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK(BM_OnFrame_isolated)->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK(BM_OnFrameEmit_in_process)->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK(BM_OnFrameEmit_isolated)->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK(BM_Status_in_process)->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK(BM_Status_isolated)->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK(BM_Decide_in_process)->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK(BM_Decide_isolated)->Unit(benchmark::kMicrosecond)->UseRealTime();

}  // namespace
