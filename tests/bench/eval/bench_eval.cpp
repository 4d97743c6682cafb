// Scoring cost on a one-hour episode: 60 GT events over 10 skills, 10,000 predicted
// intervals (a fast-firing agent). Target: a whole `score` (A-Score + baselines) < 10 ms.
#include <benchmark/benchmark.h>

#include <random>

#include "aura/eval/ascore.hpp"
#include "aura/eval/baselines.hpp"
#include "aura/eval/decisions.hpp"
#include "aura/eval/track.hpp"

using namespace aura::eval;

namespace {

constexpr double kHour = 3600.0;

Track ground_truth() {
  // 60 events of 30 s, one every 60 s.
  Track gt{kHour, {}};
  for (int i = 0; i < 60; ++i) gt.events.push_back({"skill" + std::to_string(i % 10), 60.0 * i + 10.0, 60.0 * i + 40.0});
  return gt;
}

Track predictions(std::size_t count) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> start(0.0, kHour - 1.0);
  std::uniform_real_distribution<double> length(0.2, 2.0);
  std::uniform_int_distribution<int> skill(0, 11);  // two skills absent from the GT
  Track pred{kHour, {}};
  for (std::size_t i = 0; i < count; ++i) {
    const double s = start(rng);
    pred.events.push_back({"skill" + std::to_string(skill(rng)), s, std::min(kHour, s + length(rng))});
  }
  return pred;
}

void BM_AScore_OneHour(benchmark::State& state) {
  const Track gt = ground_truth();
  const Track pred = predictions(static_cast<std::size_t>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(compute_ascore(gt, pred).a_score);
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_AScore_OneHour)->Arg(10000)->Unit(benchmark::kMillisecond);

void BM_Baselines_OneHour(benchmark::State& state) {
  const Track gt = ground_truth();
  const Track pred = predictions(static_cast<std::size_t>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(compute_baselines(gt, pred).edit);
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_Baselines_OneHour)->Arg(10000)->Unit(benchmark::kMillisecond);

// What `aura-eval score` computes after loading: the A-Score and every baseline.
void BM_Score_OneHour(benchmark::State& state) {
  const Track gt = ground_truth();
  const Track pred = predictions(static_cast<std::size_t>(state.range(0)));
  for (auto _ : state) {
    benchmark::DoNotOptimize(compute_ascore(gt, pred).a_score);
    benchmark::DoNotOptimize(compute_baselines(gt, pred).edit);
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_Score_OneHour)->Arg(10000)->Unit(benchmark::kMillisecond);

void BM_ParseTrack_10k(benchmark::State& state) {
  const std::string text = to_json(predictions(10000)).dump();
  for (auto _ : state) benchmark::DoNotOptimize(parse_track(parse_json_text(text, "p.json"), "p.json"));
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(text.size()));
}
BENCHMARK(BM_ParseTrack_10k)->Unit(benchmark::kMillisecond);

// One hour of decision ticks at 10 Hz.
void BM_MergeTicks_OneHour10Hz(benchmark::State& state) {
  std::vector<DecisionTick> ticks;
  for (int i = 0; i < 36000; ++i) {
    const bool acting = (i / 50) % 3 == 0;
    ticks.push_back({i * 0.1, acting ? "EXECUTE_ACTION" : "WAIT", acting ? "skill" + std::to_string((i / 150) % 7) : ""});
  }
  for (auto _ : state) benchmark::DoNotOptimize(merge_ticks(ticks, kHour).events.size());
  state.SetItemsProcessed(state.iterations() * 36000);
}
BENCHMARK(BM_MergeTicks_OneHour10Hz)->Unit(benchmark::kMillisecond);

}  // namespace
