// The symbolic planner (planner.hpp) on the shipped cuboid_sorting task and its stacking
// profile: bt-only sorts every cuboid by itself with a shortest plan it shows in the trace;
// it replans when the person moves a cuboid; an unreachable goal is a WAIT with the reason;
// the stacking goal is planned with stack_item; in hybrid the planner moves when no model
// answers, and refuses a model move after which the goal cannot be reached.
#include <catch2/catch.hpp>

#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "auraplug/hybrid_bt/planner.hpp"
#include "engine_support.hpp"

using aura::hybrid_bt::Decision;
using aura::hybrid_bt::DecisionType;
using aura::hybrid_bt::Engine;
using aura::hybrid_bt::Mode;
using json = nlohmann::json;

namespace {

const char* const kCuboids[] = {"red_cuboid_1", "red_cuboid_2", "blue_cuboid_1", "blue_cuboid_2", "green_cuboid_1"};

std::shared_ptr<const aura::task::Task> stacking() {
  static const auto task = [] {
    aura::task::LoadOptions options;
    options.profile = "stacking";
    return std::make_shared<const aura::task::Task>(
        aura::task::load_task(std::filesystem::path(AURA_SOURCE_DIR) / "tasks" / "cuboid_sorting", options));
  }();
  return task;
}

aura::hybrid_bt::CompiledTree compile(const std::shared_ptr<const aura::task::Task>& task, Mode mode, json planner = nullptr) {
  json config = task->profile_json.at("workflow_config").at("decision_engine").at("config");
  config["mode"] = aura::hybrid_bt::to_string(mode);
  if (!planner.is_null()) config["planner"] = planner;
  return aura::hybrid_bt::compile_tree(task, aura::hybrid_bt::parse_engine_config(config, "test config"));
}

// A world over `task` with the scene observed and the robot idle.
struct Scene {
  explicit Scene(const aura::task::Task& task) : world(task) { world.patch(engine_test::steps_done({"start", "observe_scene"})); }
  json commit() { return world.commit(t += 1.0); }
  engine_test::World world;
  double t = 0.0;
};

std::string trace_of(const Decision& d) { return json(d.trace).dump(); }

json location(const std::string& object, const std::string& where) { return {{"objects", {{object, {{"location", where}}}}}}; }

}  // namespace

TEST_CASE("bt-only: the planner sorts every cuboid with a shortest plan shown in the trace", "[engine][planner]") {
  Engine engine(compile(engine_test::cuboid_sorting(), Mode::bt_only));
  Scene scene(*engine_test::cuboid_sorting());
  const auto first = engine.decide(scene.commit());
  INFO(trace_of(first));
  REQUIRE(first.type == DecisionType::execute_action);
  CHECK(first.source == "fallback:planner");
  CHECK(first.action == "pick_and_place_item");
  CHECK(first.target == json{{"destination", "red_zone"}, {"item", "red_cuboid_1"}});
  const std::string& line = first.trace.back();
  CHECK(line.find("fallback:planner ✓ goal not achieved: red_cuboid_1.location == table") == 0);
  CHECK(line.find("plan: pick_and_place_item(destination=red_zone, item=red_cuboid_1) → "
                  "pick_and_place_item(destination=red_zone, item=red_cuboid_2) → "
                  "pick_and_place_item(destination=blue_zone, item=blue_cuboid_1) → "
                  "pick_and_place_item(destination=blue_zone, item=blue_cuboid_2) → "
                  "pick_and_place_item(destination=green_zone, item=green_cuboid_1) (5 moves, 5 states expanded)") !=
        std::string::npos);
  CHECK(line.find("first move pick_and_place_item(destination=red_zone, item=red_cuboid_1): the first step of a shortest plan "
                  "(A*, h = 5 goal terms unmet), passes the gates now (50 moves could start") != std::string::npos);

  // Run every move the engine chooses (its effect is what the executor's run leaves): five
  // moves, each cuboid into the zone of its colour, then the goal holds and it waits.
  std::vector<json> moves{first.target};
  scene.world.patch(location(first.target["item"], first.target["destination"]));
  for (int i = 0; i < 10; ++i) {
    const auto d = engine.decide(scene.commit());
    if (d.type != DecisionType::execute_action) {
      CHECK(trace_of(d).find("goal holds") != std::string::npos);
      break;
    }
    moves.push_back(d.target);
    scene.world.patch(location(d.target["item"], d.target["destination"]));
  }
  REQUIRE(moves.size() == 5);
  for (const auto& move : moves) {
    const std::string item = move["item"];
    CHECK(move["destination"] == item.substr(0, item.find('_')) + "_zone");
  }
}

TEST_CASE("the planner replans when the person moves a cuboid, and leaves a held one to the person", "[engine][planner]") {
  Engine engine(compile(engine_test::cuboid_sorting(), Mode::bt_only));
  Scene scene(*engine_test::cuboid_sorting());
  CHECK(engine.decide(scene.commit()).target["item"] == "red_cuboid_1");
  SECTION("the person sorts the planned cuboid first: a new plan without it") {
    scene.world.patch(location("red_cuboid_1", "red_zone"));
    const auto d = engine.decide(scene.commit());
    INFO(trace_of(d));
    CHECK(d.target == json{{"destination", "red_zone"}, {"item", "red_cuboid_2"}});
    CHECK(d.trace.back().find("(4 moves, 4 states expanded)") != std::string::npos);
  }
  SECTION("the person holds a cuboid: its goal term is theirs, the robot plans the rest") {
    scene.world.patch(location("red_cuboid_1", "human"));
    const auto d = engine.decide(scene.commit());
    INFO(trace_of(d));
    CHECK(d.target == json{{"destination", "red_zone"}, {"item", "red_cuboid_2"}});
    CHECK(d.trace.back().find("left to the person (held): red_cuboid_1.location") != std::string::npos);
    CHECK(d.trace.back().find("(4 moves,") != std::string::npos);
  }
}

TEST_CASE("an unreachable goal is a WAIT with the reason", "[engine][planner]") {
  Engine engine(compile(engine_test::cuboid_sorting(), Mode::bt_only));
  Scene scene(*engine_test::cuboid_sorting());
  // A cuboid put into the basket can never leave it (pick_and_place_item needs it on the table).
  scene.world.patch(location("blue_cuboid_1", "basket"));
  const auto d = engine.decide(scene.commit());
  INFO(trace_of(d));
  CHECK(d.type == DecisionType::wait);
  CHECK(d.source == "fallback:planner");
  CHECK(d.message.find("goal unreachable: no plan of at most 16 moves from here (") == 0);
  CHECK(d.trace.back().find("plan: none, the goal is unreachable within 16 moves") != std::string::npos);

  SECTION("a small expansion limit proves nothing and says so") {
    Engine limited(compile(engine_test::cuboid_sorting(), Mode::bt_only, {{"max_expansions", 3}}));
    const auto l = limited.decide(scene.commit());
    CHECK(l.type == DecisionType::wait);
    CHECK(l.message == "goal not planned: no plan found within 3 expanded states");
  }
}

TEST_CASE("the planner is off, or first in hybrid, as the profile chooses", "[engine][planner]") {
  Scene scene(*engine_test::cuboid_sorting());
  const json snapshot = scene.commit();
  Engine off(compile(engine_test::cuboid_sorting(), Mode::bt_only, {{"use", "off"}}));
  CHECK(off.decide(snapshot).source == "idle:wait");
  engine_test::FakeModel model;  // any call throws "unexpected model call"
  Engine first(compile(engine_test::cuboid_sorting(), Mode::hybrid, {{"use", "first"}}), model.chat());
  const auto d = first.decide(snapshot);
  CHECK(d.source == "fallback:planner");
  CHECK(d.target["item"] == "red_cuboid_1");
  CHECK(model.requests.empty());
}

TEST_CASE("stacking: the planner stacks with stack_item, and refuses a stack that cannot be undone", "[engine][planner][stacking]") {
  Scene scene(*stacking());
  Engine engine(compile(stacking(), Mode::bt_only));
  const auto d = engine.decide(scene.commit());
  INFO(trace_of(d));
  REQUIRE(d.type == DecisionType::execute_action);
  CHECK(d.action == "stack_item");
  CHECK(d.target == json{{"base", "red_cuboid_1"}, {"item", "blue_cuboid_1"}});
  CHECK(d.trace.back().find("plan: stack_item(base=red_cuboid_1, item=blue_cuboid_1) → stack_item(base=red_cuboid_2, "
                            "item=blue_cuboid_2) (2 moves,") != std::string::npos);

  // A blue cuboid stacked anywhere else can never be moved again (stack_item needs it free),
  // so a model that stacks blue_cuboid_1 on the green one is refused.
  engine_test::FakeModel model;
  model.reply = [](const json&) {
    return engine_test::completion(json{{"decision", "EXECUTE_ACTION"}, {"action", "stack_item"}, {"message", ""},
                                        {"confidence", 0.9}, {"reason", "stack"},
                                        {"parameters", {{"item", "blue_cuboid_1"}, {"base", "green_cuboid_1"}}}}
                                       .dump());
  };
  Engine hybrid(compile(stacking(), Mode::hybrid), model.chat());
  const auto refused = hybrid.decide(scene.commit());
  INFO(trace_of(refused));
  CHECK(model.requests.size() == 1);
  CHECK(refused.type == DecisionType::wait);
  CHECK(refused.message.find("model answer refused: stack_item(base=green_cuboid_1, item=blue_cuboid_1): the planner "
                             "proves the goal cannot be reached after it") == 0);
}

TEST_CASE("hybrid: a model move that cannot reach the goal is refused; one that can runs", "[engine][planner][referee]") {
  engine_test::FakeModel model;
  json parameters = {{"item", "red_cuboid_1"}, {"destination", "blue_zone"}};
  model.reply = [&parameters](const json&) {
    return engine_test::completion(json{{"decision", "EXECUTE_ACTION"}, {"action", "pick_and_place_item"}, {"message", ""},
                                        {"confidence", 0.9}, {"reason", "next"}, {"parameters", parameters}}
                                       .dump());
  };
  Engine engine(compile(engine_test::cuboid_sorting(), Mode::hybrid), model.chat());
  Scene scene(*engine_test::cuboid_sorting());
  const auto refused = engine.decide(scene.commit());
  CHECK(refused.type == DecisionType::wait);
  CHECK(refused.message.find("model answer refused: pick_and_place_item(destination=blue_zone, item=red_cuboid_1): the planner "
                             "proves the goal cannot be reached after it (no plan of at most 16 more moves") == 0);
  CHECK(refused.trace.back().find("refused: ") != std::string::npos);

  parameters = {{"item", "green_cuboid_1"}, {"destination", "green_zone"}};  // not the planner's first move, but on a plan
  scene.t += 10.0;  // past goal_retry_s
  const auto ran = engine.decide(scene.commit());
  CHECK(ran.type == DecisionType::execute_action);
  CHECK(ran.source == "fallback:llm");
  CHECK(ran.target == parameters);

  SECTION("referee off: the same bad move runs") {
    parameters = {{"item", "red_cuboid_1"}, {"destination", "blue_zone"}};
    Engine lax(compile(engine_test::cuboid_sorting(), Mode::hybrid, {{"referee", false}}), model.chat());
    CHECK(lax.decide(scene.commit()).type == DecisionType::execute_action);
  }
}

TEST_CASE("hybrid: when no model answers the planner makes the goal's moves until the next call", "[engine][planner]") {
  Scene scene(*engine_test::cuboid_sorting());
  SECTION("no model service") {
    Engine engine(compile(engine_test::cuboid_sorting(), Mode::hybrid));
    const auto d = engine.decide(scene.commit());
    CHECK(d.type == DecisionType::execute_action);
    CHECK(d.source == "fallback:planner");
    CHECK(d.trace.back().find("fallback:planner ✓ (model: no model service) goal not achieved") == 0);
  }
  SECTION("the call fails: the planner now, and without a call until goal_retry_s") {
    engine_test::FakeModel model;
    model.reply = [](const json&) -> std::string { throw std::runtime_error("connection refused"); };
    Engine engine(compile(engine_test::cuboid_sorting(), Mode::hybrid), model.chat());
    const auto d = engine.decide(scene.commit());
    CHECK(d.source == "fallback:planner");
    CHECK(d.trace.back().find("(model: model call failed: connection refused)") != std::string::npos);
    scene.world.patch(location("red_cuboid_1", "red_zone"));  // the move ran
    const auto next = engine.decide(scene.commit());
    CHECK(model.requests.size() == 1);
    CHECK(next.source == "fallback:planner");
    CHECK(next.target["item"] == "red_cuboid_2");
    CHECK(next.trace.back().find("(the model call at 1.00 s failed, next at 6.00 s)") != std::string::npos);
  }
}

TEST_CASE("the planner grounds the catalog's instances and finds plans over its fields", "[engine][planner]") {
  const auto tree = compile(engine_test::cuboid_sorting(), Mode::bt_only);
  const aura::hybrid_bt::Planner planner(tree);
  CHECK(planner.actions().size() == 50);  // 25 pick_and_place_item + 25 stack_item bindings
  Scene scene(*engine_test::cuboid_sorting());
  for (const char* id : kCuboids) scene.world.patch(location(id, std::string(id).substr(0, std::string(id).find('_')) + "_zone"));
  const json done = scene.commit();
  const aura::hybrid_bt::SnapshotView view(done);
  const auto holds = planner.plan(tree, view, [](const aura::hybrid_bt::GroundAction&) { return true; });
  CHECK(holds.outcome == aura::hybrid_bt::PlanResult::Outcome::holds);
  CHECK(holds.moves.empty());
}
