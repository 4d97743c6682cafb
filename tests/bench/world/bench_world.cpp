// World model costs on the hand-layup model, tasks/hand_layup as the task loader loads it
// (targets: apply-patch < 5 us, digest < 2 us, JSON snapshot < 50 us). Run:
//   build/<dir>/bin/bench_world --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <spdlog/spdlog.h>

#include "../../unit/world/hand_layup_fixture.hpp"
#include "aura/task/loader.hpp"
#include "aura/world/task_adapter.hpp"

using namespace aura::world;

namespace {

WorldSpec hand_layup_spec() {
  static const WorldSpec spec =
      world_spec_from_task(aura::task::load_task(std::string(AURA_SOURCE_DIR) + "/tasks/hand_layup"));
  return spec;
}

}  // namespace
using nlohmann::json;

namespace {

// What an intent monitor typically sends each cycle.
const json& intent_patch() {
  static const json patch = json::parse(R"({
    "state": {"current_action": "add_resin", "resin_added": true, "layers_placed": 1,
              "predicted_next_action_confidence": 0.82},
    "objects": {"resin_bottle": {"location": "workplace"}},
    "steps": {"add_resin": "completed"},
    "confidence": 0.82})");
  return patch;
}

// A model that has seen a few cycles of evidence, so snapshots carry monitors and events.
void warm(WorldModel& model) {
  model.submit(aura::world::testing::evidence("intent", 1.0, intent_patch()));
  model.submit(aura::world::testing::evidence(
      "perception", 1.0, {{"objects", {{"hardener_bottle", {{"location", "workplace"}}}}}}));
  model.submit(aura::world::testing::evidence(
      "sound", 1.0, {{"events", {{{"type", "utterance"}, {"text", "bring me the roller"}}}}}));
  model.commit_cycle(1, 1.0);
}

// A benchmark of the apply path must apply: a patch the model refuses measures the refusal
// (and its warning) instead. The task's enums and types change; this says so at once.
bool applies_whole(benchmark::State& state, WorldModel& model, const Evidence& evidence) {
  const ApplyResult result = model.apply(evidence);
  if (result.applied && result.rejections.empty()) return true;
  const std::string why = result.rejections.empty() ? "refused" : result.rejections.front().to_string();
  state.SkipWithError(("the benchmark's patch is not applied whole: " + why).c_str());
  return false;
}

// Parse + type-check + fold of one patch (the writer's apply path).
void BM_ApplyPatch(benchmark::State& state) {
  WorldModel model(hand_layup_spec());
  Evidence evidence = aura::world::testing::evidence("intent", 1.0, intent_patch());
  if (!applies_whole(state, model, evidence)) return;
  for (auto _ : state) {
    ApplyResult result = model.apply(evidence);
    benchmark::DoNotOptimize(result);
  }
}
BENCHMARK(BM_ApplyPatch);

// The same where fields have owners (docs/world-model.md, Field owners): the intent monitor
// owns the location it writes, a PPE monitor another variable; every write is checked.
void BM_ApplyPatchOwned(benchmark::State& state) {
  WorldSpec spec = hand_layup_spec();
  spec.field_owners = {{"ppe_compliant", {"ppe"}}, {"resin_bottle.location", {"perception", "intent"}}};
  WorldModel model(spec);
  Evidence evidence = aura::world::testing::evidence("intent", 1.0, intent_patch());
  if (!applies_whole(state, model, evidence)) return;
  for (auto _ : state) {
    ApplyResult result = model.apply(evidence);
    benchmark::DoNotOptimize(result);
  }
}
BENCHMARK(BM_ApplyPatchOwned);

// The same from JSON text, as evidence arrives over the C ABI.
void BM_ParsePatchText(benchmark::State& state) {
  FieldTable fields(hand_layup_spec());
  const std::string text = intent_patch().dump();
  if (!parse_patch_text(fields, text).ok()) {
    state.SkipWithError("the benchmark's patch does not parse whole");
    return;
  }
  for (auto _ : state) {
    ParsedPatch parsed = parse_patch_text(fields, text);
    benchmark::DoNotOptimize(parsed);
  }
}
BENCHMARK(BM_ParsePatchText);

void BM_Digest(benchmark::State& state) {
  WorldModel model(hand_layup_spec());
  warm(model);
  for (auto _ : state) benchmark::DoNotOptimize(model.compute_digest());
}
BENCHMARK(BM_Digest);

void BM_SnapshotJson(benchmark::State& state) {
  WorldModel model(hand_layup_spec());
  warm(model);
  for (auto _ : state) {
    json snapshot = model.to_json();
    benchmark::DoNotOptimize(snapshot);
  }
}
BENCHMARK(BM_SnapshotJson);

void BM_SnapshotText(benchmark::State& state) {
  WorldModel model(hand_layup_spec());
  warm(model);
  auto snapshot = model.snapshot();
  for (auto _ : state) {
    std::string text = snapshot->text();
    benchmark::DoNotOptimize(text);
  }
}
BENCHMARK(BM_SnapshotText);

// A whole cycle: three monitors' patches submitted, folded, digest and snapshot published.
void BM_CommitCycle(benchmark::State& state) {
  spdlog::set_level(spdlog::level::off);
  WorldModel model(hand_layup_spec());
  std::uint64_t cycle = 0;
  for (auto _ : state) {
    ++cycle;
    double t = static_cast<double>(cycle);
    model.submit(aura::world::testing::evidence("intent", t, intent_patch()));
    model.submit(aura::world::testing::evidence(
        "perception", t, {{"objects", {{"hardener_bottle", {{"location", cycle % 2 ? "workplace" : "storage_area"}}}}}}));
    model.submit(aura::world::testing::evidence("sound", t, {{"events", {{{"type", "utterance"}, {"text", "ok"}}}}}));
    CycleReport report = model.commit_cycle(cycle, t);
    benchmark::DoNotOptimize(report);
  }
}
BENCHMARK(BM_CommitCycle);

void BM_SnapshotDiff(benchmark::State& state) {
  WorldModel model(hand_layup_spec());
  warm(model);
  auto before = model.snapshot();
  model.submit(aura::world::testing::evidence("perception", 2.0, {{"objects", {{"roller", {{"location", "workplace"}}}}}}));
  model.commit_cycle(2, 2.0);
  auto after = model.snapshot();
  for (auto _ : state) {
    SnapshotDiff d = diff(*before, *after);
    benchmark::DoNotOptimize(d);
  }
}
BENCHMARK(BM_SnapshotDiff);

}  // namespace
