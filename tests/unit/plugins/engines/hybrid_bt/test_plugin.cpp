// The plugin through the C ABI: loaded with the host's own loader, given a host table whose
// model_chat is a fake provider with canned answers (including malformed and unsafe ones).
#include <catch2/catch.hpp>

#include <mutex>
#include <string>
#include <vector>

#include "aura/plugin/errors.hpp"
#include "aura/plugin/host_services.hpp"
#include "aura/plugin/instance.hpp"
#include "aura/plugin/library.hpp"
#include "engine_support.hpp"

using json = nlohmann::json;

namespace {

std::filesystem::path plugin_path() {
  return std::filesystem::path(AURA_BINARY_DIR) / "lib" / "aura" / "plugins" / "aura_hybrid_bt.so";
}

// A host whose model service answers from a queue of canned bodies.
class FakeModelHost final : public aura::plugin::DefaultHostServices {
 public:
  explicit FakeModelHost(std::string task_json) : DefaultHostServices("{}", std::move(task_json)) {}

  aura_status model_chat(const std::string& /*instance*/, std::string_view request_json, std::string& response) override {
    std::lock_guard lock(mutex_);
    requests.emplace_back(request_json);
    if (answers.empty()) return AURA_NOT_SUPPORTED;
    response = answers.front();
    answers.erase(answers.begin());
    return AURA_OK;
  }

  std::vector<std::string> requests;
  std::vector<std::string> answers;

 private:
  std::mutex mutex_;
};

std::string task_json() { return json({{"name", "hand_layup"}, {"task_dir", engine_test::fixture_dir().string()}}).dump(); }

const std::vector<json> kConflict = {
    engine_test::steps_done({"start", "place_cup_on_scale", "add_resin", "add_hardener"}),
    {{"state", {{"resin_added", true}}}},
    {{"objects", {{"resin_bottle", {{"location", "workplace"}}}}}},
    engine_test::skill_status("move_resin_to_workplace", "succeeded"),
};

}  // namespace

TEST_CASE("the plugin loads, validates its config and decides through the ABI", "[engine][plugin]") {
  const auto plugin = aura::plugin::load_plugin_library(plugin_path(), "hybrid_bt");
  CHECK(plugin->info().name == "hybrid_bt");
  CHECK(plugin->info().kind == aura::plugin::Kind::decision_engine);
  CHECK(aura::plugin::validate_config(*plugin, {{"mode", "bt-only"}}, "p.json", "/workflow_config/decision_engine").empty());
  const auto problems = aura::plugin::validate_config(*plugin, {{"mode", "turbo"}}, "p.json", "/workflow_config/decision_engine");
  REQUIRE(problems.size() == 1);
  CHECK(problems[0].pointer == "/workflow_config/decision_engine/config/mode");

  FakeModelHost host(task_json());
  aura::plugin::DecisionEngineInstance engine(plugin, "engine", {{"mode", "hybrid"}}, host);

  const json dispatch = json::parse(engine.decide(engine_test::snapshot({engine_test::steps_done({"start", "place_cup_on_scale"})}).dump()));
  CHECK(dispatch["type"] == "EXECUTE_ACTION");
  CHECK(dispatch["action"] == "move_resin_to_workplace");
  CHECK(dispatch["trace"].size() > 3);

  // Conflict: the first canned answer is malformed, the second unsafe, the third valid.
  host.answers = {engine_test::completion("{\"decision\": \"EXECUTE_ACTION\""),
                  engine_test::answer("EXECUTE_ACTION", "consolidate_with_roller_force"),
                  engine_test::answer("EXECUTE_ACTION", "move_hardener_to_workplace")};
  const std::string conflict = engine_test::snapshot(kConflict).dump();
  const json malformed = json::parse(engine.decide(conflict));
  CHECK(malformed["type"] == "WAIT");
  CHECK(malformed["action"].is_null());
  CHECK(malformed["message"].get<std::string>().find("malformed answer") != std::string::npos);
  const json unsafe = json::parse(engine.decide(conflict));
  CHECK(unsafe["type"] == "WAIT");
  CHECK(unsafe["message"].get<std::string>().find("consolidate_with_roller_force ✗ trigger place_layers pending") != std::string::npos);
  const json chosen = json::parse(engine.decide(conflict));
  CHECK(chosen["type"] == "EXECUTE_ACTION");
  CHECK(chosen["action"] == "move_hardener_to_workplace");
  REQUIRE(host.requests.size() == 3);
  CHECK(json::parse(host.requests[0])["response_format"]["json_schema"]["name"] == "aura_decision");

  // No answer left: the host says AURA_NOT_SUPPORTED; the engine waits and says why.
  const json unavailable = json::parse(engine.decide(conflict));
  CHECK(unavailable["type"] == "WAIT");
  CHECK(unavailable["message"].get<std::string>().find("model call failed: model_chat failed with status 3") != std::string::npos);

  engine.reset();
  CHECK_THROWS_AS(engine.decide("not json"), aura::plugin::PluginCallError);
}

TEST_CASE("the plugin refuses a task_dir that does not load", "[engine][plugin]") {
  const auto plugin = aura::plugin::load_plugin_library(plugin_path(), "hybrid_bt");
  FakeModelHost missing(json({{"task_dir", "/nonexistent/task"}}).dump());
  CHECK_THROWS_AS(aura::plugin::DecisionEngineInstance(plugin, "engine", json::object(), missing), aura::plugin::PluginError);
  FakeModelHost no_dir(json({{"name", "x"}}).dump());
  try {
    aura::plugin::DecisionEngineInstance(plugin, "engine", json::object(), no_dir);
    FAIL("created");
  } catch (const aura::plugin::PluginError& error) {
    CHECK(std::string(error.what()).find("task_dir") != std::string::npos);
  }
}

TEST_CASE("the plugin applies the host's --set overrides to the task", "[engine][plugin]") {
  const auto plugin = aura::plugin::load_plugin_library(plugin_path(), "hybrid_bt");
  FakeModelHost host(json({{"task_dir", engine_test::fixture_dir().string()},
                           {"overrides", {"intent.confidence_threshold=0.9"}}})
                         .dump());
  aura::plugin::DecisionEngineInstance engine(plugin, "engine", {{"mode", "bt-only"}}, host);
  engine_test::World world;
  world.patch({{"state", {{"predicted_next_action_confidence", 0.8}}}}, "intent");
  const json decision = json::parse(engine.decide(world.commit(5.0).dump()));
  CHECK(decision["type"] == "ASK_HUMAN");  // 0.8 < 0.9: low confidence under the override
  CHECK(decision["source"] == "fallback:ask_human");

  FakeModelHost bad(json({{"task_dir", engine_test::fixture_dir().string()}, {"overrides", {"intent.nothing=1"}}}).dump());
  CHECK_THROWS_AS(aura::plugin::DecisionEngineInstance(plugin, "engine", json::object(), bad), aura::plugin::PluginError);
}

TEST_CASE("the plugin describes its compiled tree as aura-host --tree printed it from the library", "[engine][plugin]") {
  const auto plugin = aura::plugin::load_plugin_library(plugin_path(), "hybrid_bt");
  REQUIRE(plugin->info().abi_minor == 4);  // describe is 1.4's
  const auto task = engine_test::hand_layup();
  // The config the host gives the engine: workflow_config's, with its "mode" merged in.
  json config = json::object();
  if (const auto& use = task->profile.workflow.decision_engine) {
    if (use->config.is_object()) config = use->config;
    if (!use->mode.empty()) config["mode"] = use->mode;
  }
  aura::plugin::DefaultHostServices host("{}", task_json());
  aura::plugin::DecisionEngineInstance engine(plugin, "engine", config, host);
  REQUIRE(engine.supports_describe());
  const auto tree = aura::hybrid_bt::compile_task_tree(task);
  CHECK(engine.describe("text") == aura::hybrid_bt::tree_to_text(tree));
  CHECK(engine.describe("dot") == aura::hybrid_bt::tree_to_dot(tree));
  try {
    (void)engine.describe("svg");
    FAIL("an unknown format was described");
  } catch (const aura::plugin::PluginCallError& e) {
    CHECK(e.status() == AURA_NOT_SUPPORTED);
    CHECK(std::string(e.what()) == "instance \"engine\" (plugin \"hybrid_bt\"): describe failed with AURA_NOT_SUPPORTED: "
                                   "hybrid_bt describes its tree as \"text\" or \"dot\", not \"svg\"");
  }
}
