// Template skills chosen by the model with their arguments, and the goal-driven fallback,
// on the shipped cuboid_sorting task (templates pick_and_place_item / stack_item only, a
// profile goal): valid arguments reach the decision's target and parameters; missing,
// unknown, ill-kinded or unknown-id arguments and failing preconditions are refused with the
// reason; the model is asked for the goal only while it does not hold and the robot is idle.
#include <catch2/catch.hpp>

#include <string>
#include <vector>

#include "engine_support.hpp"

using aura::hybrid_bt::DecisionType;
using aura::hybrid_bt::Engine;
using aura::hybrid_bt::Mode;
using json = nlohmann::json;

namespace {

const char* const kCuboids[] = {"red_cuboid_1", "red_cuboid_2", "blue_cuboid_1", "blue_cuboid_2", "green_cuboid_1"};

// The engine config of the task's profile (goal_after_steps observe_scene), in `mode`.
aura::hybrid_bt::CompiledTree cuboid_tree(Mode mode) {
  const auto task = engine_test::cuboid_sorting();
  json config = task->profile_json.at("workflow_config").at("decision_engine").at("config");
  REQUIRE(config["goal_after_steps"] == json{"observe_scene"});
  config["mode"] = aura::hybrid_bt::to_string(mode);
  return aura::hybrid_bt::compile_tree(task, aura::hybrid_bt::parse_engine_config(config, "test config"));
}

// The scene observed (start and observe_scene completed), the robot idle, every cuboid on
// the table unless `extra` moves it.
json observed(double t, const std::vector<json>& extra = {}) {
  engine_test::World world(*engine_test::cuboid_sorting());
  world.patch(engine_test::steps_done({"start", "observe_scene"}));
  for (const auto& p : extra) world.patch(p);
  return world.commit(t);
}

json all_sorted() {
  json objects = json::object();
  for (const char* id : kCuboids) {
    const std::string name = id;
    objects[id] = {{"location", name.substr(0, name.find('_')) + "_zone"}};
  }
  return {{"objects", objects}};
}

std::string move_answer(const json& parameters) {
  return engine_test::completion(json{{"decision", "EXECUTE_ACTION"}, {"action", "pick_and_place_item"}, {"message", ""},
                                      {"confidence", 0.9}, {"reason", "next cuboid"}, {"parameters", parameters}}
                                     .dump());
}

std::string message_of(const aura::hybrid_bt::Decision& d) { return d.message; }

}  // namespace

TEST_CASE("the model runs a template skill with the arguments it gives", "[engine][parameters]") {
  engine_test::FakeModel model;
  model.reply = [](const json&) { return move_answer({{"item", "blue_cuboid_1"}, {"destination", "blue_zone"}}); };
  Engine engine(cuboid_tree(Mode::hybrid), model.chat());
  const auto d = engine.decide(observed(5.0));
  REQUIRE(d.type == DecisionType::execute_action);
  CHECK(d.action == "pick_and_place_item");
  CHECK(d.source == "fallback:llm");
  CHECK(d.target == json{{"item", "blue_cuboid_1"}, {"destination", "blue_zone"}});
  CHECK(d.to_json(false)["parameters"] == d.target);  // what the runtime hands the executor
  CHECK(d.trace.back().find("model → EXECUTE_ACTION pick_and_place_item(destination=blue_zone, item=blue_cuboid_1)") !=
        std::string::npos);

  // The request: why (the goal), the goal itself, the template with its kinds, the values.
  REQUIRE(model.requests.size() == 1);
  const auto& request = model.requests[0];
  CHECK(request["messages"][0]["content"].get<std::string>().find("Goal: Sort by colour") != std::string::npos);
  const json user = json::parse(request["messages"][1]["content"].get<std::string>());
  CHECK(user["situation"]["why"] == "goal");
  CHECK(user["goal"]["achieved"] == false);
  CHECK(user["goal"]["description"].get<std::string>().find("every red cuboid in red_zone") != std::string::npos);
  std::vector<std::string> ids;
  for (const auto& c : user["candidates"]) ids.push_back(c["id"]);
  CHECK(ids == std::vector<std::string>{"pick_and_place_item"});  // go_home, stop_robot and stack_item do not serve the goal
  CHECK(user["candidates"][0]["parameter_kinds"] == json{{"item", "object"}, {"destination", "region"}});
  CHECK(user["candidates"][0]["preconditions"].get<std::string>().find("{item}.location == table") != std::string::npos);
  CHECK(user["values"]["object"].size() == 5);
  CHECK(user["values"]["region"] == json{"table", "basket", "red_zone", "blue_zone", "green_zone"});
  CHECK(request["response_format"]["json_schema"]["schema"]["properties"].contains("parameters"));
}

TEST_CASE("template arguments that do not fit are refused with the reason", "[engine][parameters]") {
  struct Case {
    const char* name;
    json parameters;
    std::vector<json> world;
    const char* reason;
  };
  const std::vector<Case> cases = {
      {"a missing parameter", {{"item", "red_cuboid_1"}}, {}, "missing the argument \"destination\""},
      {"no parameters at all", json::object(), {}, "missing the argument \"item\""},
      {"an unknown key", {{"item", "red_cuboid_1"}, {"destination", "red_zone"}, {"speed", "fast"}}, {}, "found the argument \"speed\""},
      {"an object where a region is declared", {{"item", "red_cuboid_1"}, {"destination", "blue_cuboid_1"}}, {}, "expected a region id"},
      {"an unknown object id", {{"item", "purple_cuboid_9"}, {"destination", "red_zone"}}, {}, "expected a scene object id"},
      {"a number for an object", {{"item", 3}, {"destination", "red_zone"}}, {}, "expected a scene object id"},
      {"preconditions that fail with the arguments",
       {{"item", "red_cuboid_1"}, {"destination", "red_zone"}},
       {{{"objects", {{"red_cuboid_1", {{"location", "red_zone"}}}}}}},
       "pick_and_place_item(destination=red_zone, item=red_cuboid_1) ✗ preconditions: red_cuboid_1.location == red_zone"},
  };
  for (const auto& c : cases) {
    SECTION(c.name) {
      engine_test::FakeModel model;
      const json parameters = c.parameters;
      model.reply = [parameters](const json&) { return move_answer(parameters); };
      Engine engine(cuboid_tree(Mode::hybrid), model.chat());
      const auto d = engine.decide(observed(5.0, c.world));
      INFO(message_of(d));
      CHECK(model.requests.size() == 1);
      CHECK(d.type == DecisionType::wait);
      CHECK(d.action.empty());
      CHECK(d.target.is_null());
      CHECK(d.confidence == 0.0);
      CHECK(d.message.find("model answer refused: ") == 0);
      CHECK(d.message.find(c.reason) != std::string::npos);
      CHECK(d.trace.back().find("refused: ") != std::string::npos);
      CHECK(d.to_json(false).contains("parameters") == false);
    }
  }
}

TEST_CASE("arguments for a skill without parameters, or with a non-executing answer, are refused", "[engine][parameters]") {
  engine_test::FakeModel model;
  model.reply = [](const json&) {
    return engine_test::completion(json{{"decision", "EXECUTE_ACTION"}, {"action", "go_home"}, {"message", ""}, {"confidence", 0.9},
                                        {"reason", "home"}, {"parameters", {{"speed", 1}}}}
                                       .dump());
  };
  Engine engine(cuboid_tree(Mode::hybrid), model.chat());
  const auto home = engine.decide(observed(5.0));
  CHECK(home.type == DecisionType::wait);
  CHECK(home.message.find("go_home with parameters {\"speed\":1}: found arguments for a skill without parameter_kinds") !=
        std::string::npos);

  model.reply = [](const json&) {
    return engine_test::completion(json{{"decision", "WAIT"}, {"action", nullptr}, {"message", ""}, {"confidence", 0.9},
                                        {"reason", "wait"}, {"parameters", {{"item", "red_cuboid_1"}}}}
                                       .dump());
  };
  const auto waiting = engine.decide(observed(20.0));
  CHECK(waiting.type == DecisionType::wait);
  CHECK(waiting.message.find("malformed answer: answer /parameters: found arguments with WAIT") != std::string::npos);
  CHECK(model.requests.size() == 2);
}

TEST_CASE("the goal-driven fallback asks the model only while the goal does not hold", "[engine][parameters][goal]") {
  engine_test::FakeModel model;
  model.reply = [](const json&) { return engine_test::answer("WAIT", nullptr, "", 0.5, "not yet"); };
  Engine engine(cuboid_tree(Mode::hybrid), model.chat());

  SECTION("the goal holds: no call") {
    const auto d = engine.decide(observed(5.0, {all_sorted()}));
    CHECK(model.requests.empty());
    CHECK(d.type == DecisionType::wait);
    CHECK(d.source == "idle:wait");
    bool noted = false;
    for (const auto& line : d.trace) noted = noted || line.find("fallback:llm ✗ no conflict, no unhandled gesture or utterance, goal holds") == 0;
    CHECK(noted);
    CHECK(engine.model_calls() == 0);
  }
  SECTION("the scene is not observed yet (the profile's goal_after_steps): no call") {
    engine_test::World world(*engine_test::cuboid_sorting());
    const auto d = engine.decide(world.commit(1.0));
    CHECK(model.requests.empty());
    CHECK(d.type == DecisionType::wait);
    CHECK(json(d.trace).dump().find("goal pending, waits for observe_scene (pending)") != std::string::npos);
  }
  SECTION("no binding of a goal-serving skill meets its preconditions: no call") {
    json objects = json::object();
    for (const char* id : kCuboids) objects[id] = {{"location", "basket"}};
    const auto d = engine.decide(observed(5.0, {{{"objects", objects}}}));
    CHECK(model.requests.empty());
    CHECK(json(d.trace).dump().find("goal pending, no skill that serves it passes the gates") != std::string::npos);
  }
  SECTION("the robot is busy: no call") {
    const auto d = engine.decide(observed(5.0, {{{"robot", {{"status", "busy"}}}}}));
    CHECK(model.requests.empty());
    CHECK(json(d.trace).dump().find("goal pending, robot.status == busy") != std::string::npos);
  }
  SECTION("pending: asked, then not again before goal_retry_s unless a run ended") {
    CHECK(engine.decide(observed(10.0)).source == "fallback:llm");
    CHECK(model.requests.size() == 1);
    const auto soon = engine.decide(observed(12.0));
    CHECK(model.requests.size() == 1);
    CHECK(soon.source == "idle:wait");
    CHECK(json(soon.trace).dump().find("goal pending, model asked at 10.00 s, next at 15.00 s") != std::string::npos);
    engine.decide(observed(15.0));
    CHECK(model.requests.size() == 2);
    // A run that ended since the last call: asked at once.
    json ended = {{"extensions", {{"skills", {{"pick_and_place_item", {{"status", "succeeded"}, {"runs", 1}, {"last_end", 15.5}}}}}}}};
    engine.decide(observed(16.0, {ended}));
    CHECK(model.requests.size() == 3);
    // Sorted now: never again.
    for (double t : {17.0, 25.0, 40.0}) engine.decide(observed(t, {all_sorted(), ended}));
    CHECK(model.requests.size() == 3);
    CHECK(engine.model_calls() == 3);
  }
  SECTION("after a success the template can run again with other arguments") {
    model.reply = [](const json&) { return move_answer({{"item", "red_cuboid_1"}, {"destination", "red_zone"}}); };
    json ran = {{"extensions", {{"skills", {{"pick_and_place_item", {{"status", "succeeded"}, {"runs", 1}, {"last_end", 4.0}}}}}}}};
    const auto d = engine.decide(observed(5.0, {ran, {{"objects", {{"blue_cuboid_1", {{"location", "blue_zone"}}}}}}}));
    CHECK(d.type == DecisionType::execute_action);
    CHECK(d.target["item"] == "red_cuboid_1");
  }
}

namespace {

// What the runtime publishes after pick_and_place_item(blue_cuboid_1 -> blue_zone) failed
// `failures` times (runtime.cpp, skill_patch).
json failed_move(int failures) {
  const json arguments = {{"item", "blue_cuboid_1"}, {"destination", "blue_zone"}};
  return {{"extensions",
           {{"skills",
             {{"pick_and_place_item",
               {{"status", "failed"}, {"runs", failures}, {"failures", failures}, {"last_end", 4.0},
                {"instances",
                 {{{"parameters", arguments}, {"status", "failed"}, {"runs", failures}, {"failures", failures}}}}}}}}}}};
}

}  // namespace

TEST_CASE("a move that failed max_attempts runs is not retried; the template's other moves are", "[engine][parameters]") {
  engine_test::FakeModel model;
  json answer = {{"item", "blue_cuboid_1"}, {"destination", "blue_zone"}};
  model.reply = [&answer](const json&) { return move_answer(answer); };
  Engine engine(cuboid_tree(Mode::hybrid), model.chat());

  const auto refused = engine.decide(observed(5.0, {failed_move(1)}));
  INFO(message_of(refused));
  CHECK(refused.type == DecisionType::wait);
  CHECK(refused.message.find("pick_and_place_item(destination=blue_zone, item=blue_cuboid_1) ✗ failed 1 of max_attempts 1 "
                             "runs with these arguments") != std::string::npos);
  REQUIRE(model.requests.size() == 1);
  const json user = json::parse(model.requests[0]["messages"][1]["content"].get<std::string>());
  REQUIRE(user["candidates"].size() == 1);
  CHECK(user["candidates"][0]["failed_arguments"] == json::array({{{"destination", "blue_zone"}, {"item", "blue_cuboid_1"}}}));

  answer = {{"item", "red_cuboid_1"}, {"destination", "red_zone"}};
  const auto other = engine.decide(observed(11.0, {failed_move(1)}));  // after goal_retry_s
  CHECK(other.type == DecisionType::execute_action);
  CHECK(other.target == answer);

  // Failed before, but with max_attempts 2 it has one more run.
  auto config = engine_test::cuboid_sorting()->profile_json.at("workflow_config").at("decision_engine").at("config");
  config["max_attempts"] = 2;
  Engine patient(aura::hybrid_bt::compile_tree(engine_test::cuboid_sorting(),
                                               aura::hybrid_bt::parse_engine_config(config, "test config")),
                 model.chat());
  answer = {{"item", "blue_cuboid_1"}, {"destination", "blue_zone"}};
  CHECK(patient.decide(observed(5.0, {failed_move(1)})).type == DecisionType::execute_action);
  CHECK(patient.decide(observed(20.0, {failed_move(2)})).type == DecisionType::wait);

  // A failure a recovery forgave (a protective stop ended it) does not count.
  json forgiven = failed_move(1);
  forgiven["extensions"]["skills"]["pick_and_place_item"]["instances"][0]["recovered"] = 1;
  CHECK(engine.decide(observed(40.0, {forgiven})).type == DecisionType::execute_action);
}

TEST_CASE("bt-only mode never calls a model for the goal", "[engine][parameters][goal]") {
  engine_test::FakeModel model;
  Engine engine(cuboid_tree(Mode::bt_only), model.chat());
  for (double t : {5.0, 20.0, 60.0}) {
    const auto d = engine.decide(observed(t));
    CHECK(d.source == "fallback:planner");  // the planner makes the goal's moves (test_planner.cpp)
  }
  CHECK(model.requests.empty());
}

TEST_CASE("goal_after_steps must name DAG steps", "[engine][parameters][goal]") {
  const auto config = aura::hybrid_bt::parse_engine_config({{"goal_after_steps", {"observe_scene", "look_around"}}}, "test config");
  CHECK(config.goal_after_steps == std::vector<std::string>{"observe_scene", "look_around"});
  try {
    aura::hybrid_bt::compile_tree(engine_test::cuboid_sorting(), config);
    FAIL("compiled with an unknown step");
  } catch (const aura::DiagnosticError& error) {
    REQUIRE(error.diagnostics().size() == 1);
    CHECK(error.diagnostics()[0].pointer == "/goal_after_steps/1");
    CHECK(error.diagnostics()[0].message == "found \"look_around\", expected a node of the task DAG");
  }
  CHECK_THROWS_AS(aura::hybrid_bt::parse_engine_config({{"goal_after_steps", "observe_scene"}}, "test config"), aura::DiagnosticError);
}
