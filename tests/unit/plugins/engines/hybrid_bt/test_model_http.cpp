// The whole model path over a real socket: the plugin, a host whose model_chat is the real
// ModelService (libcurl client), and a local OpenAI-compatible server on 127.0.0.1
// (tests/unit/model/fake_openai_server). The server checks the request's shape; its
// replies include a valid answer, malformed JSON, an answer of the wrong shape and a 500.
#include <catch2/catch.hpp>

#include <algorithm>
#include <string>
#include <vector>

#include "fake_openai_server.hpp"
#include "aura/model/model_service.hpp"
#include "aura/plugin/host_services.hpp"
#include "aura/plugin/instance.hpp"
#include "aura/plugin/library.hpp"
#include "engine_support.hpp"

using json = nlohmann::json;

namespace {

class ModelServiceHost final : public aura::plugin::DefaultHostServices {
 public:
  ModelServiceHost(std::string task_json, aura::model::ModelService& service)
      : DefaultHostServices("{}", std::move(task_json)), service_(service) {}
  aura_status model_chat(const std::string& instance, std::string_view request_json, std::string& response) override {
    return aura::plugin::to_aura_status(service_.model_chat(instance, request_json, response));
  }

 private:
  aura::model::ModelService& service_;
};

}  // namespace

TEST_CASE("the fallback reaches a local OpenAI-compatible server through the model service", "[engine][model][http]") {
  aura::test::FakeOpenAIServer server;
  aura::model::EndpointConfig endpoint;
  endpoint.name = "default";
  endpoint.base_url = server.base_url();
  endpoint.model = "planner-test";
  endpoint.max_retries = 0;
  endpoint.timeout_s = 10.0;
  aura::model::ModelService service({{"default", endpoint}}, aura::model::ModelServiceOptions{});

  const auto plugin = aura::plugin::load_plugin_library(
      std::filesystem::path(AURA_BINARY_DIR) / "lib" / "aura" / "plugins" / "aura_hybrid_bt.so", "hybrid_bt");
  ModelServiceHost host(json({{"task_dir", engine_test::fixture_dir().string()}}).dump(), service);
  aura::plugin::DecisionEngineInstance engine(plugin, "engine", {{"mode", "hybrid"}, {"model_endpoint", "default"}}, host);

  const std::string conflict = engine_test::snapshot({
                                                          engine_test::steps_done({"start", "place_cup_on_scale", "add_resin", "add_hardener"}),
                                                          {{"state", {{"resin_added", true}}}},
                                                          {{"objects", {{"resin_bottle", {{"location", "workplace"}}}}}},
                                                          engine_test::skill_status("move_resin_to_workplace", "succeeded"),
                                                      })
                                   .dump();
  const std::string valid = json::parse(engine_test::answer("EXECUTE_ACTION", "return_resin_to_storage", "", 0.9, "resin done"))
                                .dump();
  server.script({aura::test::Reply::http_status(200, valid), aura::test::Reply::malformed_json(),
                 aura::test::Reply::canned(), aura::test::Reply::http_status(500, "overloaded")});

  const json chosen = json::parse(engine.decide(conflict));
  CHECK(chosen["type"] == "EXECUTE_ACTION");
  CHECK(chosen["action"] == "return_resin_to_storage");
  CHECK(chosen["confidence"] == Approx(0.9));

  const json malformed = json::parse(engine.decide(conflict));
  CHECK(malformed["type"] == "WAIT");
  CHECK(malformed["action"].is_null());

  const json wrong_shape = json::parse(engine.decide(conflict));  // the server's generic canned content
  CHECK(wrong_shape["type"] == "WAIT");
  CHECK(wrong_shape["message"].get<std::string>().find("malformed answer: answer") != std::string::npos);

  const json failed = json::parse(engine.decide(conflict));
  CHECK(failed["type"] == "WAIT");
  CHECK(failed["message"].get<std::string>().find("model call failed") != std::string::npos);

  const auto requests = server.requests();
  REQUIRE(requests.size() == 4);
  for (const auto& request : requests) {
    CHECK(request.shape_errors.empty());
    CHECK(request.json["model"] == "planner-test");  // filled by the service, not the engine
    CHECK_FALSE(request.json.contains("x-aura-endpoint"));
    CHECK(request.json["response_format"]["json_schema"]["name"] == "aura_decision");
  }
  CHECK(service.accounting().records().size() == 4);
}

// The goal-driven fallback over the socket, on the shipped cuboid_sorting task (template
// skills only): the server's scripted model answers pick_and_place_item with arguments --
// first an id the scene does not have (refused, no robot action), then a valid one, which
// becomes the decision's target and parameters. Once the goal holds, no request is sent.
TEST_CASE("the goal-driven fallback sends a template skill's arguments over HTTP", "[engine][model][http][goal]") {
  int answered = 0;  // touched by the server thread only while the engine waits for it
  aura::test::FakeOpenAIServer::Options options;
  options.responder = [&answered](const json&) {
    const std::string item = answered++ == 0 ? "purple_cuboid_9" : "green_cuboid_1";
    return json{{"decision", "EXECUTE_ACTION"}, {"action", "pick_and_place_item"}, {"message", ""}, {"confidence", 0.8},
                {"reason", "sort it"}, {"parameters", {{"item", item}, {"destination", "green_zone"}}}}
        .dump();
  };
  aura::test::FakeOpenAIServer server(options);
  aura::model::EndpointConfig endpoint;
  endpoint.name = "default";
  endpoint.base_url = server.base_url();
  endpoint.model = "planner-test";
  endpoint.max_retries = 0;
  endpoint.timeout_s = 10.0;
  aura::model::ModelService service({{"default", endpoint}}, aura::model::ModelServiceOptions{});

  const auto task = engine_test::cuboid_sorting();
  const auto plugin = aura::plugin::load_plugin_library(
      std::filesystem::path(AURA_BINARY_DIR) / "lib" / "aura" / "plugins" / "aura_hybrid_bt.so", "hybrid_bt");
  ModelServiceHost host(json({{"task_dir", task->dir.string()}}).dump(), service);
  aura::plugin::DecisionEngineInstance engine(
      plugin, "engine", {{"mode", "hybrid"}, {"model_endpoint", "default"}, {"goal_after_steps", {"observe_scene"}}}, host);

  auto world_at = [&](double t, bool sorted) {
    engine_test::World world(*task);
    world.patch(engine_test::steps_done({"start", "observe_scene"}));
    if (sorted) {
      world.patch({{"objects", {{"red_cuboid_1", {{"location", "red_zone"}}}, {"red_cuboid_2", {{"location", "red_zone"}}},
                                {"blue_cuboid_1", {{"location", "blue_zone"}}}, {"blue_cuboid_2", {{"location", "blue_zone"}}},
                                {"green_cuboid_1", {{"location", "green_zone"}}}}}});
    }
    return world.commit(t).dump();
  };

  const json refused = json::parse(engine.decide(world_at(2.0, false)));
  CHECK(refused["type"] == "WAIT");
  CHECK(refused["message"].get<std::string>().find("expected a scene object id") != std::string::npos);
  CHECK_FALSE(refused.contains("parameters"));

  const json chosen = json::parse(engine.decide(world_at(8.0, false)));  // after goal_retry_s (5 s)
  CHECK(chosen["type"] == "EXECUTE_ACTION");
  CHECK(chosen["action"] == "pick_and_place_item");
  CHECK(chosen["parameters"] == json{{"item", "green_cuboid_1"}, {"destination", "green_zone"}});
  CHECK(chosen["source"] == "fallback:llm");

  const json done = json::parse(engine.decide(world_at(20.0, true)));
  CHECK(done["type"] == "WAIT");
  CHECK(server.request_count() == 2);
  for (const auto& request : server.requests()) {
    CHECK(request.shape_errors.empty());
    const json user = json::parse(request.json["messages"][1]["content"].get<std::string>());
    CHECK(user["situation"]["why"] == "goal");
    CHECK(user["goal"]["achieved"] == false);
    CHECK(user["values"]["region"].size() == 5);
    // The strict schema (the server checks the subset) confines the arguments to the scene's ids.
    const json& parameters = request.json["response_format"]["json_schema"]["schema"]["properties"]["parameters"];
    CHECK(parameters["required"] == json{"destination", "item"});
    CHECK(parameters["additionalProperties"] == false);
    const json& items = parameters["properties"]["item"]["enum"];
    CHECK(items.size() == user["values"]["object"].size() + 1);
    CHECK(std::find(items.begin(), items.end(), "green_cuboid_1") != items.end());
    CHECK(std::find(items.begin(), items.end(), "purple_cuboid_9") == items.end());
    CHECK(items.back().is_null());
    CHECK(parameters["properties"]["destination"]["enum"].size() == 6);
  }
}

// The planner as referee over the socket (docs/decision-engine.md, "The planner"): the
// server's model sends red_cuboid_1 into the basket, from which it can never reach
// red_zone. The answer passes every gate, but the planner proves the goal unreachable after
// it, so the robot does nothing and the decision says why.
TEST_CASE("a model move that cannot reach the goal is refused by the planner, over HTTP", "[engine][model][http][planner]") {
  aura::test::FakeOpenAIServer::Options options;
  options.responder = [](const json&) {
    return json{{"decision", "EXECUTE_ACTION"}, {"action", "pick_and_place_item"}, {"message", ""}, {"confidence", 0.8},
                {"reason", "tidy up"}, {"parameters", {{"item", "red_cuboid_1"}, {"destination", "basket"}}}}
        .dump();
  };
  aura::test::FakeOpenAIServer server(options);
  aura::model::EndpointConfig endpoint;
  endpoint.name = "default";
  endpoint.base_url = server.base_url();
  endpoint.model = "planner-test";
  endpoint.max_retries = 0;
  endpoint.timeout_s = 10.0;
  aura::model::ModelService service({{"default", endpoint}}, aura::model::ModelServiceOptions{});
  const auto task = engine_test::cuboid_sorting();
  const auto plugin = aura::plugin::load_plugin_library(
      std::filesystem::path(AURA_BINARY_DIR) / "lib" / "aura" / "plugins" / "aura_hybrid_bt.so", "hybrid_bt");
  ModelServiceHost host(json({{"task_dir", task->dir.string()}}).dump(), service);
  aura::plugin::DecisionEngineInstance engine(
      plugin, "engine", {{"mode", "hybrid"}, {"model_endpoint", "default"}, {"goal_after_steps", {"observe_scene"}}}, host);
  engine_test::World world(*task);
  world.patch(engine_test::steps_done({"start", "observe_scene"}));
  const json refused = json::parse(engine.decide(world.commit(2.0).dump()));
  CHECK(server.request_count() == 1);
  CHECK(refused["type"] == "WAIT");
  CHECK(refused["action"].is_null());
  CHECK(refused["message"].get<std::string>().find("model answer refused: pick_and_place_item(destination=basket, "
                                                   "item=red_cuboid_1): the planner proves the goal cannot be reached") == 0);
}
