// Process isolation of skill executors and decision engines (aura/plugin/isolation.hpp):
// the same fixture .so in aura-plugin-runner answers as in-process (runs, status, the end
// reported through run_finished, maintain and its refusals, decisions, reset), and a fault
// -- SIGSEGV, a hang past the deadline -- fails the call with the reason and is survived
// by a restart that starts the plugin afresh from its config.
#include <catch2/catch.hpp>

#include <chrono>
#include <map>
#include <string>
#include <thread>

#include "aura/plugin/instance.hpp"
#include "aura/plugin/isolation.hpp"
#include "aura/plugin/task_plugins.hpp"
#include "fixtures.hpp"

using namespace aura::plugin;

namespace {

aura::task::Isolation isolation(double deadline_s = 5.0, int max_restarts = 3) {
  aura::task::Isolation iso;
  iso.process = true;
  iso.deadline_s = deadline_s;
  iso.max_restarts = max_restarts;
  iso.restart_backoff_s = 0.0;
  return iso;
}

template <class T>
struct Isolated {
  Isolated(const std::string& plugin, Kind kind, const nlohmann::json& config, const aura::task::Isolation& iso)
      : loaded(load_isolated_plugin(fixtures::plugin(plugin), plugin, kind)),
        instance(loaded, "iso", isolated_config(*loaded, "iso", config, iso), services) {}
  DefaultHostServices services{R"({"ready":true})"};
  std::shared_ptr<const LoadedPlugin> loaded;
  T instance;
};

// A call's PluginCallError, with its status and message.
template <class Fn>
std::pair<aura_status, std::string> failure(Fn&& fn) {
  try {
    fn();
  } catch (const PluginCallError& e) {
    return {e.status(), e.what()};
  }
  return {AURA_OK, ""};
}

}  // namespace

TEST_CASE("an isolated skill executor runs, reports and refuses as it does in-process") {
  Isolated<SkillExecutorInstance> e("fixture_executor", Kind::skill_executor, nlohmann::json::object(), isolation());
  REQUIRE(e.loaded->isolated());
  CHECK(e.loaded->info().kind == Kind::skill_executor);
  CHECK(e.instance.served() == nlohmann::json::parse(R"({"executors": ["fixture"], "skills": ["*"]})"));
  const std::uint64_t run = e.instance.start(R"({"skill": "pick"})");
  CHECK(run == 1);
  // One run at a time: the plugin's AURA_BUSY and reason come back as they are.
  const auto busy = failure([&] { e.instance.start(R"({"skill": "pick"})"); });
  CHECK(busy.first == AURA_BUSY);
  CHECK(busy.second.find("run 1 is still running") != std::string::npos);
  RunStatus s = e.instance.status(run);
  CHECK(s.state == AURA_RUN_RUNNING);
  CHECK(s.progress == 0.5);
  CHECK(s.message == "moving");
  s = e.instance.status(run);
  CHECK(s.state == AURA_RUN_SUCCEEDED);
  CHECK(s.progress == 1.0);
  CHECK(s.message == "done after 2 polls");
  // run_finished came back over the service channel (served by the host's thread for the
  // runner, so it may land just after status answered).
  auto reports = e.services.run_reports();
  for (int i = 0; i < 200 && reports.empty(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    reports = e.services.run_reports();
  }
  REQUIRE(reports.size() == 1);
  CHECK(reports[0].run == run);
  CHECK(reports[0].state == AURA_RUN_SUCCEEDED);
  CHECK(failure([&] { e.instance.status(99); }).first == AURA_NOT_FOUND);
  // maintain: an answer, a refusal with its reason.
  REQUIRE(e.instance.supports_maintain());
  const auto state = e.instance.maintain({{"action", "robot_state"}});
  REQUIRE(state);
  CHECK((*state)["robot_mode"] == "RUNNING");
  const auto refused = failure([&] { e.instance.maintain({{"action", "clear_protective_stop"}}); });
  CHECK(refused.first == AURA_BUSY);
  CHECK(refused.second.find("refuses within 5 s") != std::string::npos);
  CHECK_FALSE(e.instance.isolation()->down);
}

TEST_CASE("an isolated decision engine decides exactly as in-process") {
  const nlohmann::json config = {{"action", "fetch_roller"}};
  Isolated<DecisionEngineInstance> isolated("fixture_engine", Kind::decision_engine, config, isolation());
  DefaultHostServices services;
  DecisionEngineInstance local(load_plugin_library(fixtures::plugin("fixture_engine"), "fixture_engine"), "local",
                               config, services);
  for (const char* world : {R"({"ready":false})", R"({"ready":true})", R"({"ready":true})"})
    CHECK(isolated.instance.decide(world) == local.decide(world));
  isolated.instance.reset();
  local.reset();
  CHECK(isolated.instance.decide(R"({"ready":true})") == local.decide(R"({"ready":true})"));
  CHECK(isolated.instance.decide(R"({"ready":true})").find("EXECUTE_ACTION") != std::string::npos);
  CHECK(isolated.instance.supports_describe() == local.supports_describe());
}

TEST_CASE("a plugin isolated as the wrong kind is refused, naming both kinds") {
  try {
    load_isolated_plugin(fixtures::plugin("fixture_executor"), "fixture_executor", Kind::decision_engine);
    FAIL("expected a PluginError");
  } catch (const PluginError& e) {
    CHECK(e.code() == ErrorCode::wrong_kind);
    CHECK(std::string(e.what()).find("is a skill_executor, not a decision_engine") != std::string::npos);
  }
}

TEST_CASE("an isolated executor that segfaults fails the call with the signal; its restart starts afresh") {
  Isolated<SkillExecutorInstance> e("fixture_executor_segv", Kind::skill_executor, {{"after_calls", 2}}, isolation());
  const std::uint64_t run = e.instance.start(R"({"skill": "pick"})");
  CHECK(e.instance.status(run).state == AURA_RUN_RUNNING);
  const auto pid = e.instance.isolation()->pid;
  const auto crashed = failure([&] { e.instance.status(run); });  // the third call
  CHECK(crashed.first == AURA_ERROR);
  CHECK(crashed.second.find("SIGSEGV") != std::string::npos);
  CHECK(crashed.second.find("during status") != std::string::npos);
  auto state = e.instance.isolation();
  CHECK(state->down);
  REQUIRE(state->faults.size() == 1);
  // The next call restarts it: a new process, the plugin created from its config, which
  // knows no run of the old one.
  const auto unknown = failure([&] { e.instance.status(run); });
  CHECK(unknown.first == AURA_NOT_FOUND);
  state = e.instance.isolation();
  CHECK_FALSE(state->down);
  CHECK(state->restarts == 1);
  CHECK(state->pid != pid);
  CHECK(e.instance.start(R"({"skill": "pick"})") == 1);
}

TEST_CASE("an isolated engine that hangs in decide is killed at its deadline") {
  Isolated<DecisionEngineInstance> e("fixture_engine_hang", Kind::decision_engine, {{"after_decides", 1}},
                                     isolation(0.3, 0));
  CHECK(e.instance.decide("{}").find("fixture decide 1") != std::string::npos);
  const auto start = std::chrono::steady_clock::now();
  const auto hung = failure([&] { e.instance.decide("{}"); });
  const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  CHECK(hung.first == AURA_ERROR);
  CHECK(hung.second.find("decide did not return within its deadline of 0.30 s") != std::string::npos);
  CHECK(waited >= 0.3);
  CHECK(waited < 3.0);  // killed, not waited out
  CHECK(e.instance.isolation()->gave_up);  // max_restarts 0
  const auto down = failure([&] { e.instance.decide("{}"); });
  CHECK(down.second.find("is down for good") != std::string::npos);
}

TEST_CASE("a workflow_config isolates the executor and the engine it marks, and the table says so") {
  std::vector<aura::Diagnostic> diagnostics;
  const auto workflow = aura::task::parse_workflow_config(nlohmann::json::parse(R"({
    "skill_executors": [{"name": "arm", "plugin": "fixture_executor", "isolation": "process"}],
    "decision_engine": {"plugin": "fixture_engine", "config": {"action": "fetch"}, "isolation": "process"},
    "monitors": [{"name": "camera", "plugin": "fixture_monitor", "config": {"label": "x"}}]})"),
                                                          "task_profile.json", "/workflow_config", diagnostics);
  REQUIRE(diagnostics.empty());
  Registry registry(SearchPath({{fixtures::plugin_dir(), "test"}}));
  DefaultHostServices services;
  const TaskPlugins plugins = instantiate_task_plugins(workflow, "task_profile.json", registry, services);
  INFO((plugins.errors.empty() ? "" : plugins.errors.front()));
  REQUIRE(plugins.ok());
  REQUIRE(plugins.skill_executors.size() == 1);
  CHECK(plugins.skill_executors[0]->isolation());
  REQUIRE(plugins.decision_engine);
  CHECK(plugins.decision_engine->isolation());
  CHECK(plugins.decision_engine->decide(R"({"ready":true})").find("EXECUTE_ACTION") != std::string::npos);
  CHECK_FALSE(plugins.monitors[0]->isolation());
  std::map<std::string, std::string> status;
  for (const auto& row : plugins.rows) status[row.instance] = row.status;
  CHECK(status["arm"] == "ok, isolated");
  CHECK(status["fixture_engine"] == "ok, isolated");
  CHECK(status["camera"] == "ok");
}
