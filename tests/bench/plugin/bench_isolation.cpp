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
  auto plugin = load_isolated_plugin(kPlugin, "fixture_monitor", iso);
  return std::make_unique<MonitorInstance>(plugin, "m", isolated_config(*plugin, "m", config, iso), services);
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

BENCHMARK(BM_OnFrame_in_process)->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK(BM_OnFrame_isolated)->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK(BM_OnFrameEmit_in_process)->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK(BM_OnFrameEmit_isolated)->Unit(benchmark::kMicrosecond)->UseRealTime();

}  // namespace
