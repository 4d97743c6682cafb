// bench_voice: what a spoken question costs, and what of it the cycle pays.
#include <benchmark/benchmark.h>

#include "aura/voice/voice.hpp"

namespace {

const std::string kQuestion = "Should I bring the resin or the hardener?";

// The worker's part: espeak-ng synthesis of one question (about 2.5 s of audio).
void BM_Synthesize(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(aura::voice::synthesize(kQuestion, {"en-us", 160}));
}
BENCHMARK(BM_Synthesize)->Unit(benchmark::kMillisecond);

// The cycle's part: say() queues the text and returns (the worker drains in the background;
// the queue is bounded, so a full queue makes say() drop, which is as cheap).
void BM_Say(benchmark::State& state) {
  aura::voice::Options options;
  options.max_queue = 1u << 20;
  aura::voice::Voice voice(options, {});
  for (auto _ : state) benchmark::DoNotOptimize(voice.say(kQuestion, "question", 1.0));
}
BENCHMARK(BM_Say)->Unit(benchmark::kMicrosecond)->Iterations(2000);

}  // namespace

BENCHMARK_MAIN();
