// Stepping a simulated world through a task's DAG: the skills' trigger_after_steps,
// preconditions and effects alone decide which robot intervention fires when (the
// deterministic arbitration of paper §5.4). Only the evaluator is used, no world model.
#include <catch2/catch.hpp>

#include <functional>

#include "aura/task/loader.hpp"

using namespace aura::task;

namespace {

const std::filesystem::path kTasks = std::filesystem::path(AURA_SOURCE_DIR) / "tasks";

// The world as field -> value, with the dispatch rule of DESIGN §7 (leaf 3): a skill is
// eligible when it is automatic, its trigger steps are completed, its preconditions hold
// and the robot is idle.
class SimulatedWorld {
 public:
  explicit SimulatedWorld(const Task& task) : task_(task) {
    for (const auto& [field, value] : task.initial_fields()) fields_.set(field, value);
  }

  void set(const std::string& field, Value value) { fields_.set(field, std::move(value)); }
  std::string text(const std::string& field) const { return std::get<std::string>(*fields_.lookup(field)); }
  void complete(const std::string& step) { set("steps." + step, std::string("completed")); }

  std::vector<const Skill*> eligible() const {
    std::vector<const Skill*> out;
    if (text("robot.status") != "idle") return out;
    for (const Skill& skill : task_.skills) {
      if (!skill.auto_dispatch()) continue;
      bool triggered = true;
      for (const std::string& step : skill.trigger_after_steps) triggered = triggered && text("steps." + step) == "completed";
      if (triggered && skill.preconditions.holds(fields_)) out.push_back(&skill);
    }
    return out;
  }

  // Runs eligible skills one at a time until none is; returns what fired. Two eligible at
  // once would be a conflict for the model, which a deterministic task must not have.
  std::vector<std::string> dispatch() {
    std::vector<std::string> fired;
    for (auto now = eligible(); !now.empty(); now = eligible()) {
      INFO("conflict between " << now.front()->id << " and " << now.back()->id);
      REQUIRE(now.size() == 1);
      const Skill& skill = *now.front();
      set("robot.status", std::string("busy"));
      REQUIRE(eligible().empty());  // nothing is dispatched while the robot is busy
      for (const Assignment& effect : skill.effects) set(effect.field, effect.value);
      set("robot.status", std::string("idle"));
      fired.push_back(skill.id);
      REQUIRE(fired.size() < 20);
    }
    return fired;
  }

 private:
  const Task& task_;
  MapResolver fields_;
};

// What the intent monitor would write when the human finishes a step.
using HumanEffects = std::map<std::string, std::vector<std::pair<std::string, Value>>>;

// Walks the DAG in topological order; human steps complete by themselves (with their
// effects), robot steps must have been completed by a skill's effects. Returns the fired
// skills with the step after which each fired.
std::vector<std::pair<std::string, std::string>> walk(const Task& task, SimulatedWorld& world, const HumanEffects& effects,
                                                      const std::function<void(const std::string&)>& before_step = {}) {
  std::vector<std::pair<std::string, std::string>> fired;
  for (const std::string& id : task.dag.topological_order()) {
    const Node& node = *task.dag.find(id);
    if (before_step) before_step(id);
    if (node.assignee == Assignee::robot) {
      INFO("robot step " << id << " was not completed by any skill");
      CHECK(world.text("steps." + id) == "completed");
    } else {
      world.complete(id);
      if (auto it = effects.find(id); it != effects.end())
        for (const auto& [field, value] : it->second) world.set(field, value);
    }
    for (const std::string& skill : world.dispatch()) fired.emplace_back(skill, id);
  }
  return fired;
}

HumanEffects hand_layup_human() {
  HumanEffects effects{{"add_resin", {{"resin_added", true}}},
                       {"add_hardener", {{"hardener_added", true}}},
                       {"weigh_mixture", {{"mixture_weighed", true}}},
                       {"mix_resin", {{"mixture_mixed", true}}},
                       {"return_hardener_bottle", {{"hardener_bottle.location", std::string("storage_area")}}}};
  for (std::int64_t i = 1; i <= 4; ++i) {
    effects["place_sheet_" + std::to_string(i)] = {{"layers_placed", i}};
    effects["apply_resin_" + std::to_string(i)] = {{"layers_resined", i}};
  }
  return effects;
}

}  // namespace

TEST_CASE("hand_layup: the four ground-truth interventions fire in order, each after its step", "[task][interventions]") {
  const Task task = load_task(kTasks / "hand_layup");
  SimulatedWorld world(task);
  const auto fired = walk(task, world, hand_layup_human());
  const std::vector<std::pair<std::string, std::string>> expected = {
      {"move_resin_to_workplace", "place_cup_on_scale"},
      {"move_hardener_to_workplace", "add_resin"},
      {"consolidate_with_roller_force", "apply_resin_4"},
      // consolidation completes the robot's consolidate_laminate step, which triggers the
      // return at once: both fire in the dispatch chain after apply_resin_4
      {"return_resin_to_storage", "apply_resin_4"},
  };
  CHECK(fired == expected);
  CHECK(world.text("resin_bottle.location") == "storage_area");
  CHECK(world.text("hardener_bottle.location") == "storage_area");
  CHECK(world.text("roller.location") == "storage_area");
}

TEST_CASE("hand_layup: interventions follow the world model, not the clock", "[task][interventions]") {
  const Task task = load_task(kTasks / "hand_layup");

  SECTION("the human already fetched the resin: the robot does not bring it") {
    SimulatedWorld world(task);
    world.set("resin_bottle.location", std::string("workplace"));
    const auto fired = walk(task, world, hand_layup_human());
    REQUIRE_FALSE(fired.empty());
    CHECK(fired.front().first == "move_hardener_to_workplace");
    CHECK(fired.size() == 3);
  }
  SECTION("perception lost the hardener bottle: no hardener delivery, the rest goes on") {
    SimulatedWorld world(task);
    world.set("hardener_bottle.location", std::string("unknown"));
    const auto fired = walk(task, world, hand_layup_human(), [&](const std::string& step) {
      if (step == "return_hardener_bottle") world.set("hardener_bottle.location", std::string("workplace"));
    });
    std::vector<std::string> ids;
    for (const auto& [id, step] : fired) ids.push_back(id);
    CHECK(ids == std::vector<std::string>{"move_resin_to_workplace", "consolidate_with_roller_force", "return_resin_to_storage"});
  }
  SECTION("a busy robot defers dispatch until it is idle") {
    SimulatedWorld world(task);
    world.complete("start");
    world.complete("place_cup_on_scale");
    world.set("robot.status", std::string("busy"));
    CHECK(world.eligible().empty());
    world.set("robot.status", std::string("idle"));
    REQUIRE(world.eligible().size() == 1);
    CHECK(world.eligible().front()->id == "move_resin_to_workplace");
  }
  SECTION("only three sheets resined: no consolidation yet") {
    SimulatedWorld world(task);
    for (const std::string& id : task.dag.topological_order()) {
      if (id == "apply_resin_4") break;
      world.complete(id);
    }
    world.set("layers_resined", std::int64_t{3});
    world.set("resin_added", true);
    world.set("hardener_added", true);
    world.set("resin_bottle.location", std::string("workplace"));
    world.set("hardener_bottle.location", std::string("workplace"));
    CHECK(world.eligible().empty());
    world.complete("apply_resin_4");
    CHECK(world.eligible().empty());  // the step is marked done but the counter says 3
    world.set("layers_resined", std::int64_t{4});
    REQUIRE(world.eligible().size() == 1);
    CHECK(world.eligible().front()->id == "consolidate_with_roller_force");
  }
}

TEST_CASE("tea_preparation: six interventions in order from two templates and one program", "[task][interventions]") {
  const Task task = load_task(kTasks / "tea_preparation");
  SimulatedWorld world(task);
  const HumanEffects human{{"approach_kettle", {{"kettle.lid", std::string("open")}}},
                           {"fill_kettle", {{"kettle.filled", true}}},
                           {"remove_tea_bag", {{"tea_bag.location", std::string("counter")}}}};
  const auto fired = walk(task, world, human);
  std::vector<std::string> ids;
  for (const auto& [id, step] : fired) ids.push_back(id);
  CHECK(ids == std::vector<std::string>{"bring_water_bottle", "close_lid_and_switch_on_kettle", "return_water_bottle",
                                        "stage_cup", "stage_tea_bag", "return_tea_bag"});
  CHECK(world.text("kettle.power") == "on");
  CHECK(world.text("water_bottle.location") == "storage_shelf");
  CHECK(world.text("tea_bag.location") == "storage_shelf");
  CHECK(world.text("cup.location") == "counter");
}

TEST_CASE("instantiate_skill binds a template for any object and region", "[task][interventions]") {
  const Task task = load_task(kTasks / "tea_preparation");
  const Skill cup = instantiate_skill(task, "pick_and_place_item", {{"item", std::string("cup")}, {"destination", std::string("counter")}});
  MapResolver world;
  for (const auto& [field, value] : task.initial_fields()) world.set(field, value);
  CHECK(cup.preconditions.holds(world));
  REQUIRE(cup.effects.size() == 1);
  CHECK(cup.effects[0].field == "cup.location");
  CHECK(std::get<std::string>(cup.effects[0].value) == "counter");
  CHECK(cup.program == std::optional<std::string>("programs/pick_and_place_item.prog"));

  CHECK_THROWS_AS(instantiate_skill(task, "pick_and_place_item", {{"item", std::string("spaceship")}, {"destination", std::string("counter")}}),
                  aura::DiagnosticError);
  CHECK_THROWS_AS(instantiate_skill(task, "pick_and_place_item", {{"item", std::string("cup")}}), aura::DiagnosticError);
  CHECK_THROWS_AS(instantiate_skill(task, "no_such_skill", {}), aura::DiagnosticError);
  try {
    instantiate_skill(task, "return_item_to_storage", {{"item", std::string("cup")}, {"colour", std::string("red")}});
    FAIL("expected an error");
  } catch (const aura::DiagnosticError& e) {
    REQUIRE(e.diagnostics().size() == 1);
    CHECK(e.diagnostics()[0].message.find("\"colour\"") != std::string::npos);
    CHECK(e.diagnostics()[0].file.find("robot_skills.json") != std::string::npos);
  }
}

TEST_CASE("cuboid_sorting: the goal is configuration; the same skills reach either goal", "[task][interventions]") {
  LoadOptions retrieval_options;
  retrieval_options.profile = "selective_retrieval";
  const Task sorting = load_task(kTasks / "cuboid_sorting");
  const Task retrieval = load_task(kTasks / "cuboid_sorting", retrieval_options);
  auto run = [](const Task& task, const std::vector<std::pair<std::string, std::string>>& moves) {
    MapResolver world;
    for (const auto& [field, value] : task.initial_fields()) world.set(field, value);
    for (const auto& [item, destination] : moves) {
      const Skill move = instantiate_skill(task, "pick_and_place_item", {{"item", item}, {"destination", destination}});
      REQUIRE(move.preconditions.holds(world));
      for (const Assignment& effect : move.effects) world.set(effect.field, effect.value);
    }
    return world;
  };
  const std::vector<std::pair<std::string, std::string>> sort_moves = {
      {"red_cuboid_1", "red_zone"}, {"red_cuboid_2", "red_zone"}, {"blue_cuboid_1", "blue_zone"}, {"blue_cuboid_2", "blue_zone"},
      {"green_cuboid_1", "green_zone"}};
  const std::vector<std::pair<std::string, std::string>> retrieve_moves = {{"red_cuboid_1", "basket"}, {"red_cuboid_2", "basket"}};

  const MapResolver sorted = run(sorting, sort_moves);
  CHECK(sorting.profile.goal->achieved.holds(sorted));
  CHECK_FALSE(retrieval.profile.goal->achieved.holds(sorted));

  const MapResolver retrieved = run(retrieval, retrieve_moves);
  CHECK(retrieval.profile.goal->achieved.holds(retrieved));
  CHECK_FALSE(sorting.profile.goal->achieved.holds(retrieved));

  MapResolver start;
  for (const auto& [field, value] : sorting.initial_fields()) start.set(field, value);
  CHECK_FALSE(sorting.profile.goal->achieved.holds(start));
  CHECK_FALSE(retrieval.profile.goal->achieved.holds(start));
}
