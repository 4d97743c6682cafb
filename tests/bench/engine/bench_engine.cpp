// decide() cost on the hand-layup tree without the model, and nodes visited per decision.
// The snapshots come from the real world model; decide() gets the parsed snapshot (what the
// plugin has after parsing the host's JSON); BM_plugin_path adds parsing and the answer's
// serialization, the full cost of one decide call through the ABI minus the C glue.
#include <benchmark/benchmark.h>

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "auraplug/hybrid_bt/engine.hpp"
#include "auraplug/hybrid_bt/tree.hpp"
#include "aura/task/loader.hpp"
#include "aura/world/task_adapter.hpp"
#include "aura/world/world_model.hpp"

namespace {

using json = nlohmann::json;
using aura::hybrid_bt::Mode;

std::shared_ptr<const aura::task::Task> hand_layup() {
  static const auto task = std::make_shared<const aura::task::Task>(
      aura::task::load_task(std::filesystem::path(AURA_SOURCE_DIR) / "tests/fixtures/engine/hand_layup"));
  return task;
}

json snapshot_of(const std::vector<json>& patches, double t) {
  aura::world::WorldModel model(aura::world::world_spec_from_task(*hand_layup()));
  for (const auto& patch : patches) {
    aura::world::Evidence evidence;
    evidence.source = "bench";
    evidence.t = t;
    evidence.patch = patch;
    model.submit(std::move(evidence));
  }
  model.commit_cycle(1, t);
  return model.snapshot()->json();
}

// The situations a hand-layup run spends its ticks in.
const std::vector<std::pair<std::string, json>>& scenarios() {
  static const std::vector<std::pair<std::string, json>> all = {
      {"idle_wait", snapshot_of({}, 10.0)},
      {"dispatch", snapshot_of({{{"steps", {{"start", "completed"}, {"place_cup_on_scale", "completed"}}}}}, 10.0)},
      {"robot_busy", snapshot_of({{{"steps", {{"start", "completed"}, {"place_cup_on_scale", "completed"}}}},
                                  {{"robot", {{"status", "busy"}}}}},
                                 10.0)},
      {"safety_abort", snapshot_of({{{"state", {{"ppe_compliant", false}}}}}, 10.0)},
      {"gesture", snapshot_of({{{"events", {{{"type", "gesture"}, {"gesture", "Open_Palm"}}}}}}, 10.0)},
      {"conflict_ask", snapshot_of({{{"steps", {{"start", "completed"}, {"place_cup_on_scale", "completed"},
                                                {"add_resin", "completed"}, {"add_hardener", "completed"}}}},
                                    {{"state", {{"resin_added", true}}}},
                                    {{"objects", {{"resin_bottle", {{"location", "workplace"}}}}}},
                                    {{"extensions", {{"skills", {{"move_resin_to_workplace", {{"status", "succeeded"}, {"runs", 1}}}}}}}}},
                                   10.0)},
  };
  return all;
}

aura::hybrid_bt::Engine make_engine(Mode mode) {
  aura::hybrid_bt::EngineConfig config;
  config.mode = mode;
  return aura::hybrid_bt::Engine(aura::hybrid_bt::compile_tree(hand_layup(), config));
}

void BM_decide(benchmark::State& state) {
  const auto& [name, snapshot] = scenarios().at(static_cast<std::size_t>(state.range(0)));
  auto engine = make_engine(Mode::bt_only);
  std::size_t nodes = 0;
  for (auto _ : state) {
    auto decision = engine.decide(snapshot);
    nodes = decision.nodes_visited;
    benchmark::DoNotOptimize(decision);
  }
  state.SetLabel(name);
  state.counters["nodes_visited"] = static_cast<double>(nodes);
  state.counters["tree_nodes"] = static_cast<double>(engine.tree().node_count());
}
BENCHMARK(BM_decide)->DenseRange(0, 5)->Unit(benchmark::kMicrosecond);

// A mixed sequence: the mean cost and nodes visited over the six situations.
void BM_decide_mixed(benchmark::State& state) {
  auto engine = make_engine(Mode::hybrid);  // no model call happens in these situations but conflict
  std::vector<const json*> sequence;
  for (const auto& [name, snapshot] : scenarios())
    if (name != "conflict_ask") sequence.push_back(&snapshot);
  std::uint64_t nodes = 0, decisions = 0;
  std::size_t i = 0;
  for (auto _ : state) {
    auto decision = engine.decide(*sequence[i]);
    nodes += decision.nodes_visited;
    ++decisions;
    i = (i + 1) % sequence.size();
    benchmark::DoNotOptimize(decision);
  }
  state.counters["nodes_per_decision"] = decisions ? static_cast<double>(nodes) / static_cast<double>(decisions) : 0.0;
}
BENCHMARK(BM_decide_mixed)->Unit(benchmark::kMicrosecond);

// Parse the snapshot text, decide, serialize the decision: what the plugin does per call.
void BM_plugin_path(benchmark::State& state) {
  const std::string text = scenarios().at(1).second.dump();
  auto engine = make_engine(Mode::bt_only);
  for (auto _ : state) {
    const json snapshot = json::parse(text);
    std::string out = engine.decide(snapshot).to_json(true).dump();
    benchmark::DoNotOptimize(out);
  }
  state.counters["snapshot_bytes"] = static_cast<double>(text.size());
}
BENCHMARK(BM_plugin_path)->Unit(benchmark::kMicrosecond);

std::shared_ptr<const aura::task::Task> cuboid_sorting() {
  static const auto task = std::make_shared<const aura::task::Task>(
      aura::task::load_task(std::filesystem::path(AURA_SOURCE_DIR) / "tasks/cuboid_sorting"));
  return task;
}

// One goal-driven model call on cuboid sorting (a template over 5 cuboids x 5 regions):
// the candidate gates over every argument set, the request with its strict schema, a canned
// WAIT parsed back. range(0) argument sets have failed before (extensions.skills.*.instances),
// so the cost of the per-argument bookkeeping shows against 0.
void BM_goal_call(benchmark::State& state) {
  const auto task = cuboid_sorting();
  json config = task->profile_json.at("workflow_config").at("decision_engine").at("config");
  config["mode"] = "hybrid";
  const std::string wait = json{{"choices", {{{"message", {{"role", "assistant"}, {"content",
      json{{"decision", "WAIT"}, {"action", nullptr}, {"message", ""}, {"confidence", 0.5}, {"reason", "bench"}}.dump()}}}}}}}
                               .dump();
  aura::hybrid_bt::Engine engine(aura::hybrid_bt::compile_tree(task, aura::hybrid_bt::parse_engine_config(config, "bench")),
                                 [&wait](const std::string&) { return wait; });
  json instances = json::array();
  const char* cuboids[] = {"red_cuboid_1", "red_cuboid_2", "blue_cuboid_1", "blue_cuboid_2", "green_cuboid_1"};
  for (int i = 0; i < state.range(0); ++i)
    instances.push_back({{"parameters", {{"item", cuboids[i % 5]}, {"destination", i < 5 ? "table" : "basket"}}},
                         {"status", "failed"}, {"runs", 1}, {"failures", 1}});
  aura::world::WorldModel model(aura::world::world_spec_from_task(*task));
  aura::world::Evidence evidence;
  evidence.source = "bench";
  evidence.t = 5.0;
  evidence.patch = {{"steps", {{"start", "completed"}, {"observe_scene", "completed"}}},
                    {"extensions", {{"skills", {{"pick_and_place_item", {{"status", "failed"}, {"runs", state.range(0)},
                                                                         {"instances", instances}}}}}}}};
  model.submit(std::move(evidence));
  model.commit_cycle(1, 5.0);
  const json snapshot = model.snapshot()->json();
  std::uint64_t calls = 0;
  for (auto _ : state) {
    engine.reset();  // forget the last goal-driven call, so every decide asks
    auto decision = engine.decide(snapshot);
    benchmark::DoNotOptimize(decision);
  }
  calls = engine.model_calls();
  state.counters["model_calls_per_decide"] = static_cast<double>(calls) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_goal_call)->Arg(0)->Arg(10)->Unit(benchmark::kMicrosecond);

void BM_compile_tree(benchmark::State& state) {
  aura::hybrid_bt::EngineConfig config;
  for (auto _ : state) {
    auto tree = aura::hybrid_bt::compile_tree(hand_layup(), config);
    benchmark::DoNotOptimize(tree);
  }
}
BENCHMARK(BM_compile_tree)->Unit(benchmark::kMicrosecond);

}  // namespace
