// The goal planner's cost (planner.hpp): one bt-only decide() on cuboid sorting where the
// planner makes the move (the goal check, the gates of every first move, the A* search and
// the trace), the search alone, and the referee's proof that a bad move cannot reach the
// goal. range(0) is the number of cuboids: 5 is the shipped task; 4, 8 and 16 are the same
// task with that many cuboids (colours red, blue, green in turn, every one on the table,
// the goal every cuboid in the zone of its colour), generated once into a temp folder.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "auraplug/hybrid_bt/engine.hpp"
#include "auraplug/hybrid_bt/planner.hpp"
#include "auraplug/hybrid_bt/tree.hpp"
#include "aura/task/loader.hpp"
#include "aura/world/task_adapter.hpp"
#include "aura/world/world_model.hpp"

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

json read_json(const fs::path& file) {
  std::ifstream in(file);
  return json::parse(in);
}

void write_json(const fs::path& file, const json& value) { std::ofstream(file) << value.dump(2); }

// tasks/cuboid_sorting with `count` cuboids.
fs::path generated_task(int count) {
  const fs::path source = fs::path(AURA_SOURCE_DIR) / "tasks/cuboid_sorting";
  const fs::path dir = fs::temp_directory_path() / ("aura_bench_planner_" + std::to_string(count));
  fs::remove_all(dir);
  fs::copy(source, dir, fs::copy_options::recursive);
  const char* colours[] = {"red", "blue", "green"};
  json scene = read_json(dir / "initial_scene.json");
  json objects = json::array(), relations = json::array(), ids = json::array();
  std::string goal;
  for (int i = 0; i < count; ++i) {
    const std::string colour = colours[i % 3];
    const std::string id = colour + "_cuboid_" + std::to_string(i / 3 + 1);
    objects.push_back({{"id", id}, {"class", "cuboid"}, {"description", colour + " cuboid"}, {"location", "table"},
                       {"attributes", {{"colour", colour}, {"on_top_of", "none"}}}});
    relations.push_back({{"subject", id}, {"relation", "on"}, {"object", "table"}});
    ids.push_back(id);
    if (!goal.empty()) goal += " and ";
    goal.append(id).append(".location == ").append(colour).append("_zone");
  }
  scene["objects"] = objects;
  scene["relations"] = relations;
  write_json(dir / "initial_scene.json", scene);
  json profile = read_json(dir / "task_profile.json");
  profile["goal"]["achieved"] = goal;
  profile["workflow_config"]["monitors"][0]["config"]["objects"] = ids;
  write_json(dir / "task_profile.json", profile);
  return dir;
}

std::shared_ptr<const aura::task::Task> task_with(int count) {
  static std::map<int, std::shared_ptr<const aura::task::Task>> tasks;
  auto& task = tasks[count];
  if (!task) {
    const fs::path dir = count == 5 ? fs::path(AURA_SOURCE_DIR) / "tasks/cuboid_sorting" : generated_task(count);
    task = std::make_shared<const aura::task::Task>(aura::task::load_task(dir));
  }
  return task;
}

aura::hybrid_bt::CompiledTree tree_for(const std::shared_ptr<const aura::task::Task>& task) {
  json config = task->profile_json.at("workflow_config").at("decision_engine").at("config");
  config["mode"] = "bt-only";
  return aura::hybrid_bt::compile_tree(task, aura::hybrid_bt::parse_engine_config(config, "bench"));
}

// The scene observed, the robot idle, every cuboid on the table (patch: more evidence).
json observed(const aura::task::Task& task, const json& patch = json::object()) {
  aura::world::WorldModel model(aura::world::world_spec_from_task(task));
  aura::world::Evidence evidence;
  evidence.source = "bench";
  evidence.t = 5.0;
  evidence.patch = {{"steps", {{"start", "completed"}, {"observe_scene", "completed"}}}};
  model.submit(std::move(evidence));
  if (!patch.empty()) {
    aura::world::Evidence more;
    more.source = "bench";
    more.t = 5.0;
    more.patch = patch;
    model.submit(std::move(more));
  }
  model.commit_cycle(1, 5.0);
  return model.snapshot()->json();
}

void BM_planner_decide(benchmark::State& state) {
  const auto task = task_with(static_cast<int>(state.range(0)));
  aura::hybrid_bt::Engine engine(tree_for(task));
  const json snapshot = observed(*task);
  std::string source;
  for (auto _ : state) {
    auto decision = engine.decide(snapshot);
    source = decision.source;
    benchmark::DoNotOptimize(decision);
  }
  if (source != "fallback:planner") state.SkipWithError(("the planner did not decide: " + source).c_str());
  state.counters["ground_actions"] = static_cast<double>(aura::hybrid_bt::Planner(engine.tree()).actions().size());
}
BENCHMARK(BM_planner_decide)->Arg(4)->Arg(5)->Arg(8)->Arg(16)->Unit(benchmark::kMicrosecond);

// The search alone, every first move allowed (no gates).
void BM_plan_search(benchmark::State& state) {
  const auto task = task_with(static_cast<int>(state.range(0)));
  const auto tree = tree_for(task);
  const aura::hybrid_bt::Planner planner(tree);
  const json snapshot = observed(*task);
  const aura::hybrid_bt::SnapshotView view(snapshot);
  aura::hybrid_bt::PlanResult plan;
  for (auto _ : state) {
    plan = planner.plan(tree, view, [](const aura::hybrid_bt::GroundAction&) { return true; });
    benchmark::DoNotOptimize(plan);
  }
  state.counters["moves"] = static_cast<double>(plan.moves.size());
  state.counters["expanded"] = static_cast<double>(plan.expanded);
  state.counters["fields"] = static_cast<double>(planner.field_count());
}
BENCHMARK(BM_plan_search)->Arg(4)->Arg(5)->Arg(8)->Arg(16)->Unit(benchmark::kMicrosecond);

// The referee on the shipped task: red_cuboid_1 into blue_zone can never be undone, so the
// search exhausts every state the other four cuboids can reach (the proof's cost).
void BM_referee_proof(benchmark::State& state) {
  const auto task = task_with(5);
  const auto tree = tree_for(task);
  const aura::hybrid_bt::Planner planner(tree);
  const json snapshot = observed(*task);
  const aura::hybrid_bt::SnapshotView view(snapshot);
  const auto bad = aura::task::instantiate_skill(*task, "pick_and_place_item",
                                                 {{"item", std::string("red_cuboid_1")}, {"destination", std::string("blue_zone")}});
  aura::hybrid_bt::PlanResult plan;
  for (auto _ : state) {
    plan = planner.plan_after(tree, view, bad);
    benchmark::DoNotOptimize(plan);
  }
  if (plan.outcome != aura::hybrid_bt::PlanResult::Outcome::unreachable) state.SkipWithError("not proved unreachable");
  state.counters["expanded"] = static_cast<double>(plan.expanded);
}
BENCHMARK(BM_referee_proof)->Unit(benchmark::kMillisecond);

}  // namespace
