// The study's wall time (docs/performance.md): BM_StudyOneRun is one condition on one
// shipped episode (the oracle replay on hand_layup's twin_seed7: load, run, score), the
// unit a study repeats; BM_StudyPaper is the whole studies/paper.json (72 runs), registered
// only with AURA_BENCH_PAPER_STUDY=1 because it takes minutes.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <sstream>

#include <spdlog/spdlog.h>

#include "aura/eval/study.hpp"
#include "aura/host/study_run.hpp"

namespace {

namespace fs = std::filesystem;

aura::eval::Study one_run_study() {
  const std::string root = AURA_SOURCE_DIR;
  const auto document = nlohmann::json::parse(R"({"format": "aura-study/1",
    "episodes": [{"name": "hand_layup", "task": "tasks/hand_layup", "source": "tasks/hand_layup/episodes/twin_seed7",
                  "set": ["model_endpoints.default.base_url=http://127.0.0.1:9/v1"]}],
    "tables": [{"name": "one", "kind": "ablation", "intent": ["oracle"]}]})");
  return aura::eval::parse_study(document, "bench", root);
}

void run(benchmark::State& state, const aura::eval::Study& study) {
  spdlog::set_level(spdlog::level::err);
  aura::host::StudyRunOptions options;
  options.out_dir = fs::path(AURA_BINARY_DIR) / "bench_study_out";
  std::size_t runs = 0;
  for (auto _ : state) {
    std::ostringstream progress;
    const auto results = aura::host::run_study(study, options, progress);
    for (const auto& r : results)
      for (const auto& row : r.rows)
        for (const auto& cell : row.cells)
          if (cell.status == aura::eval::StudyCell::Status::ok) ++runs;
    benchmark::DoNotOptimize(results.data());
  }
  state.counters["runs"] = benchmark::Counter(static_cast<double>(runs) / static_cast<double>(state.iterations()));
}

void BM_StudyOneRun(benchmark::State& state) { run(state, one_run_study()); }
BENCHMARK(BM_StudyOneRun)->Unit(benchmark::kMillisecond)->UseRealTime();

[[maybe_unused]] const bool paper_registered = [] {
  if (!std::getenv("AURA_BENCH_PAPER_STUDY")) return false;
  benchmark::RegisterBenchmark("BM_StudyPaper", [](benchmark::State& state) {
    run(state, aura::eval::load_study(std::string(AURA_SOURCE_DIR) + "/studies/paper.json"));
  })->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);
  return true;
}();

}  // namespace
