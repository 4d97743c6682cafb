// Loading and configuring plugins, as `aura-host --check` and the runtime's start do it.
//
//   BM_LoadAndConfigure10  ten distinct plugin libraries from a cold registry: search,
//                          dlopen, negotiate, compile each config schema, validate each
//                          config, create each instance. (Teardown -- destroy and dlclose
//                          -- is excluded from the timing.)
//   BM_Configure10         the same ten instances with the libraries already loaded:
//                          validation and create only.
#include <benchmark/benchmark.h>

#include <memory>
#include <string>
#include <vector>

#include "aura/plugin/instance.hpp"
#include "aura/plugin/registry.hpp"

namespace {

using aura::plugin::DefaultHostServices;
using aura::plugin::MonitorInstance;
using aura::plugin::Registry;
using aura::plugin::SearchPath;

constexpr int kPlugins = 10;

const nlohmann::json kConfig = {{"label", "bench"}, {"emit_on_frame", false}};

SearchPath bench_path() {
  return SearchPath(std::vector<aura::plugin::SearchDir>{{AURA_BENCH_PLUGIN_DIR, "--plugin-path"}});
}

std::vector<std::unique_ptr<MonitorInstance>> configure_all(Registry& registry, DefaultHostServices& services) {
  std::vector<std::unique_ptr<MonitorInstance>> instances;
  for (int i = 0; i < kPlugins; ++i) {
    const std::string name = "bench_plugin_" + std::to_string(i);
    auto plugin = registry.load(name);
    if (!aura::plugin::validate_config(*plugin, kConfig, "bench", "/m").empty()) throw std::logic_error("invalid");
    instances.push_back(std::make_unique<MonitorInstance>(std::move(plugin), name, kConfig, services));
  }
  return instances;
}

void BM_LoadAndConfigure10(benchmark::State& state) {
  DefaultHostServices services;
  for (auto _ : state) {
    auto registry = std::make_unique<Registry>(bench_path());
    auto instances = configure_all(*registry, services);
    benchmark::DoNotOptimize(instances.data());
    state.PauseTiming();
    instances.clear();
    registry.reset();  // the last reference: the libraries are unloaded here
    state.ResumeTiming();
  }
  state.SetItemsProcessed(state.iterations() * kPlugins);
}
BENCHMARK(BM_LoadAndConfigure10)->Unit(benchmark::kMillisecond);

void BM_Configure10(benchmark::State& state) {
  DefaultHostServices services;
  Registry registry(bench_path());
  configure_all(registry, services);  // load once
  for (auto _ : state) {
    auto instances = configure_all(registry, services);
    benchmark::DoNotOptimize(instances.data());
  }
  state.SetItemsProcessed(state.iterations() * kPlugins);
}
BENCHMARK(BM_Configure10)->Unit(benchmark::kMicrosecond);

}  // namespace
