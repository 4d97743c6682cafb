// No leak of the expert (paper §5.4) through the engine's prompt: the shipped hand-layup
// episode replayed into the real world model (the replay monitor's logic, from the
// episode's step_state events and from its annotations), and the engine's model request
// built from each snapshot. With no robot of the engine's own acting, nothing the expert
// robot decided may reach the prompt: robot_status and the variables a robot step sets keep
// their schema defaults, and the robot's steps stay pending, through all four expert
// interventions. What is robot-derived is read from the task's twin.json here (by_skill
// steps and their "state"), not from the generator's own list.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <set>

#include "auraplug/hybrid_bt/config.hpp"
#include "auraplug/hybrid_bt/model_prompt.hpp"
#include "auraplug/hybrid_bt/tree.hpp"
#include "auraplug/replay/replay.hpp"
#include "aura/task/expression.hpp"
#include "aura/task/loader.hpp"
#include "aura/world/task_adapter.hpp"
#include "aura/world/world_model.hpp"
#include "expert_fields.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const fs::path kTask = fs::path(AURA_SOURCE_DIR) / "tasks" / "hand_layup";
const fs::path kEpisode = kTask / "episodes" / "twin_seed7";

json read_json(const fs::path& file) {
  std::ifstream in(file);
  return json::parse(in);
}

// Replays the episode into a world model and checks the world of every engine prompt;
// returns how many prompts fell inside an expert intervention.
int check_prompts(aura::replay::Replayer& replayer, const aura::task::Task& task,
                  const aura::hybrid_bt::CompiledTree& tree, const json& annotations) {
  const aura::test::ExpertFields robot = aura::test::expert_fields(kTask / "twin.json");
  aura::world::WorldModel model(aura::world::world_spec_from_task(task));
  const double duration = annotations["duration"];
  int during = 0;
  std::uint64_t cycle = 0;
  for (double t = 0.0; t < duration; t += 0.5) {
    if (auto belief = replayer.take_due(static_cast<std::int64_t>(t * 1e9))) {
      aura::world::Evidence evidence;
      evidence.source = "replay";
      evidence.t = t;
      evidence.patch = replayer.evidence(*belief);
      model.submit(std::move(evidence));
    }
    model.commit_cycle(++cycle, t);
    const json snapshot = model.snapshot()->json();
    const aura::task::SnapshotView view(snapshot);
    const json request = aura::hybrid_bt::build_model_request(tree, view, {});
    const json world = json::parse(request["messages"][1]["content"].get<std::string>())["world"];
    for (const auto& iv : annotations["interventions"])
      if (t >= iv["start"].get<double>() && t < iv["end"].get<double>()) ++during;
    INFO("prompt at t = " << t << " s: " << world.dump());
    for (const auto& name : robot.variables) {
      const aura::task::Variable* v = task.state.find(name);
      REQUIRE(v);
      if (world["state"].contains(name)) CHECK(world["state"][name] == aura::task::to_json(v->default_value));
    }
    for (const auto& step : world["steps"])
      if (robot.steps.count(step["id"])) CHECK(step["status"] == "pending");
  }
  return during;
}

}  // namespace

TEST_CASE("engine prompt: the shipped episode replayed carries nothing of the expert robot") {
  const auto task = std::make_shared<const aura::task::Task>(aura::task::load_task(kTask));
  const auto tree = aura::hybrid_bt::compile_tree(task, aura::hybrid_bt::parse_engine_config({{"mode", "hybrid"}}, "test"));
  const auto model = aura::support::TaskModel::from_read_task(aura::task::to_read_task_json(*task));
  const json annotations = read_json(kEpisode / "annotations.json");
  REQUIRE(annotations["interventions"].size() == 4);

  SECTION("from the step_state events (replay from: events)") {
    aura::replay::ReplayConfig config;
    config.from = aura::replay::ReplayConfig::From::events;
    aura::replay::Replayer replayer(config, model);
    std::ifstream events(kEpisode / "events.jsonl");
    int step_states = 0;
    for (std::string line; std::getline(events, line);) {
      const json event = json::parse(line);
      if (event.value("type", "") != "step_state") continue;
      replayer.schedule_event(event);
      ++step_states;
    }
    REQUIRE(step_states > 20);
    CHECK(check_prompts(replayer, *task, tree, annotations) > 100);
  }
  SECTION("from the annotations (replay from: annotations)") {
    aura::replay::Replayer replayer(aura::replay::ReplayConfig{}, model);
    replayer.schedule_annotations(aura::eval::load_annotations((kEpisode / "annotations.json").string()));
    CHECK(check_prompts(replayer, *task, tree, annotations) > 100);
  }
}
