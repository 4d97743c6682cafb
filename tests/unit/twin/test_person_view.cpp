// An episode records the person's side only (aura/twin/person_view.hpp, paper §5.4): the
// expert robot's steps, robot_status and the variables its steps set never reach the
// episode's events or annotations, what the person does is all still there, and a task
// with nothing robot-derived records exactly what the twin reports.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

#include "aura/twin/episode.hpp"
#include "aura/twin/person_view.hpp"
#include "aura/twin/script.hpp"
#include "aura/twin/source.hpp"
#include "temp_dir.hpp"
#include "twin_fixture.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using aura::twin::RobotMode;

namespace {

std::vector<json> lines(const fs::path& file) {
  std::vector<json> out;
  std::ifstream in(file);
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) out.push_back(json::parse(line));
  return out;
}

aura::twin::TwinOptions expert(double fps = 2.0) {
  aura::twin::TwinOptions o;
  o.fps = fps;
  o.seed = 7;
  o.robot = RobotMode::expert;
  return o;
}

}  // namespace

TEST_CASE("person view: a generated hand-layup episode leaves out the robot's steps and variables") {
  const auto& task = aura::test::hand_layup();
  const auto derived = aura::twin::robot_derived(task, aura::test::hand_layup_script());
  CHECK(derived.steps == std::set<std::string>{"consolidate_laminate", "return_resin_bottle"});
  CHECK(derived.variables == std::set<std::string>{"consolidated", "robot_status"});
  aura::test::TempDir dir;
  aura::twin::generate_episode(task, dir.path() / "ep", expert());
  std::size_t step_states = 0;
  std::set<std::string> actions;
  for (const auto& e : lines(dir.path() / "ep" / "events.jsonl")) {
    if (e["type"] != "step_state") continue;
    ++step_states;
    for (const auto& s : derived.steps) CHECK_FALSE(e["steps"].contains(s));
    for (const auto& v : derived.variables) CHECK_FALSE(e["state"].contains(v));
    CHECK(e["steps"].size() == task.dag.nodes.size() - 2);
    CHECK(e["state"].size() == task.state.variables.size() - 2);
    // The person's next step, never the robot's.
    CHECK_FALSE(derived.steps.count(e["state"]["predicted_next_action"].get<std::string>()));
    actions.insert(e["state"]["current_action"].get<std::string>());
  }
  CHECK(step_states > 20);
  CHECK(actions.count("apply_resin_4"));
  CHECK(actions.count("return_hardener_bottle"));
  const json annotations = json::parse(std::ifstream(dir.path() / "ep" / "annotations.json"));
  CHECK(annotations["interventions"].size() == 4);  // the expert track stays: the scorer reads it
  CHECK(annotations["withheld"]["steps"] == json{"consolidate_laminate", "return_resin_bottle"});
  std::set<std::string> annotated;
  for (const auto& s : annotations["steps"]) annotated.insert(s["step"].get<std::string>());
  for (const auto& node : task.dag.nodes)
    CHECK(annotated.count(node.id) == (node.id == task.dag.start || derived.steps.count(node.id) ? 0u : 1u));
  for (const auto& k : annotations["state_keyframes"])
    for (const auto& v : derived.variables) CHECK_FALSE(k["state"].contains(v));
}

TEST_CASE("person view: robot=expert sources filter the same way, robot=follow reports everything") {
  const auto& task = aura::test::hand_layup();
  aura::twin::TwinSource expert_source(task, aura::test::hand_layup_script(), expert(), "twin:robot=expert");
  aura::twin::TwinOptions follow = expert();
  follow.robot = RobotMode::follow;
  aura::twin::TwinSource follow_source(task, aura::test::hand_layup_script(), follow, "twin");
  bool expert_first = true, follow_first = true;
  for (int i = 0; i < 60; ++i) {
    const auto expert_set = expert_source.next();
    const auto follow_set = follow_source.next();
    REQUIRE(expert_set);
    REQUIRE(follow_set);
    for (const auto& e : expert_set->events)
      if (e["type"] == "step_state") {
        CHECK_FALSE(e["state"].contains("robot_status"));
        CHECK_FALSE(e["steps"].contains("consolidate_laminate"));
        expert_first = false;
      }
    for (const auto& e : follow_set->events)
      if (e["type"] == "step_state" && follow_first) {
        CHECK(e["state"].contains("robot_status"));
        follow_first = false;
      }
  }
  CHECK_FALSE(expert_first);
  CHECK_FALSE(follow_first);
  CHECK(expert_source.ground_truth()->contains("withheld"));
  CHECK_FALSE(follow_source.ground_truth()->contains("withheld"));
}

TEST_CASE("person view: a task with nothing robot-derived is recorded exactly as the twin reports it") {
  const auto& task = aura::test::cuboid_sorting();
  const auto script = aura::twin::load_script(task, std::nullopt);
  aura::twin::PersonView view(task, script);
  CHECK(view.withheld().steps.empty());
  CHECK(view.withheld().variables.empty());
  aura::twin::Twin twin(task, script, expert());
  std::size_t step_states = 0;
  while (!twin.finished()) {
    for (const auto& e : twin.advance()) {
      const auto kept = view.filter(e);
      REQUIRE(kept);
      CHECK(*kept == e);
      step_states += e["type"] == "step_state" ? 1 : 0;
    }
  }
  CHECK(step_states > 3);
  json annotations = view.annotations(twin.annotations());
  annotations.erase("withheld");
  CHECK(annotations == twin.annotations());
}
