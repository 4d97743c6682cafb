// The behaviour of the two examples, built out of tree by the sdk_out_of_tree test (a
// CTest fixture) and loaded here through the host library like any plugin.
#include <catch2/catch.hpp>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include "aura/plugin/instance.hpp"
#include "aura/plugin/registry.hpp"

using aura::plugin::DefaultHostServices;
using aura::plugin::FrameView;
using aura::plugin::MonitorInstance;
using aura::plugin::PluginCallError;
using aura::plugin::PluginError;
using aura::plugin::Registry;
using aura::plugin::SearchPath;
using aura::plugin::SkillExecutorInstance;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

const fs::path kWork = AURA_EXAMPLES_WORK_DIR;
const fs::path kTask = fs::path(AURA_SOURCE_DIR) / "tests" / "fixtures" / "tasks" / "sdk_examples";

Registry example_registry() {
  return Registry(SearchPath({{kWork / "heart_rate_monitor", "--plugin-path"}, {kWork / "timed_executor", "--plugin-path"}}));
}

FrameView frame_at(double t_s) {
  static const std::uint8_t pixel[3] = {};
  FrameView f;
  f.width = 1;
  f.height = 1;
  f.stride = 3;
  f.timestamp_ns = static_cast<std::int64_t>(t_s * 1e9);
  f.stream = "workspace";
  f.data = pixel;
  return f;
}

std::string create_error(Registry& registry, const json& config, DefaultHostServices& services) {
  try {
    MonitorInstance m(registry.load("heart_rate_monitor"), "hr", config, services);
  } catch (const PluginError& e) {
    return e.what();
  }
  return "(created)";
}

}  // namespace

TEST_CASE("heart_rate_monitor: emits each new sample at its time, with the stress flag") {
  auto registry = example_registry();
  DefaultHostServices services("{}", json{{"task_dir", kTask.string()}}.dump());
  const auto plugin = registry.load("heart_rate_monitor");
  CHECK(aura::plugin::validate_config(*plugin, json{{"csv", "heart_rate.csv"}, {"threshold_bpm", "high"}}, "p.json",
                                      "/m")
            .front()
            .message == "found string \"high\", expected number");

  MonitorInstance monitor(plugin, "hr", {{"csv", "heart_rate.csv"}, {"threshold_bpm", 100}}, services);
  CHECK(monitor.capabilities() == json::parse(R"({"every_n_frames": 1, "slow": false})"));
  monitor.start();
  for (double t : {0.5, 0.7, 3.2, 3.9, 10.0}) monitor.on_frame(frame_at(t));
  monitor.stop();
  std::vector<json> patches;
  for (const auto& e : services.evidence()) {
    CHECK(e.source == "hr");
    patches.push_back(e.patch);
  }
  CHECK(patches == std::vector<json>{
                       json::parse(R"({"operator": {"heart_rate": 72, "stress_high": false}})"),
                       json::parse(R"({"operator": {"heart_rate": 104, "stress_high": true}})"),
                       json::parse(R"({"operator": {"heart_rate": 97, "stress_high": false}})"),
                   });
  const auto logs = services.log_lines(AURA_LOG_INFO);
  REQUIRE(logs.size() == 1);
  CHECK(logs[0] == "hr: 6 heart-rate samples, stress threshold 100 bpm");
}

TEST_CASE("heart_rate_monitor: a missing or malformed CSV fails create with the file and line") {
  auto registry = example_registry();
  DefaultHostServices services;
  CHECK(create_error(registry, {{"csv", "/nonexistent/hr.csv"}}, services) ==
        "instance \"hr\" (plugin \"heart_rate_monitor\"): create failed with AURA_INVALID_ARGUMENT: cannot open "
        "heart-rate CSV /nonexistent/hr.csv: No such file or directory");
  const fs::path bad = fs::temp_directory_path() / "aura_hr_bad.csv";
  std::ofstream(bad) << "t_s,bpm\n0,70\n1;71\n";
  CHECK(create_error(registry, {{"csv", bad.string()}}, services) ==
        "instance \"hr\" (plugin \"heart_rate_monitor\"): create failed with AURA_INVALID_ARGUMENT: " + bad.string() +
            ":3: found \"1;71\", expected \"t_s,bpm\"");
  std::ofstream(bad) << "0,70\n2,-5\n";
  CHECK(create_error(registry, {{"csv", bad.string()}}, services) ==
        "instance \"hr\" (plugin \"heart_rate_monitor\"): create failed with AURA_INVALID_ARGUMENT: " + bad.string() +
            ":2: found \"2,-5\", expected a positive bpm after the comma");
  fs::remove(bad);
}

TEST_CASE("timed_executor: a run takes its estimated duration on the host clock") {
  auto registry = example_registry();
  DefaultHostServices services;
  SkillExecutorInstance executor(registry.load("timed_executor"), "dry_run",
                                 {{"default_duration_s", 10.0}, {"max_parallel", 1}, {"skills", {"a", "b"}}},
                                 services);
  CHECK(executor.served() == json::parse(R"({"executors": ["timed"], "skills": ["a", "b"]})"));
  const auto run = executor.start(R"({"skill":"a","skill_definition":{"estimated_duration_s":0.02}})");
  CHECK(executor.status(run).state == AURA_RUN_RUNNING);
  try {
    executor.start(R"({"skill":"b"})");
    FAIL("a second run was accepted beyond max_parallel");
  } catch (const PluginCallError& e) {
    CHECK(e.status() == AURA_BUSY);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(30));
  const auto done = executor.status(run);
  CHECK(done.state == AURA_RUN_SUCCEEDED);
  CHECK(done.progress == 1.0);

  const auto second = executor.start(R"({"skill":"b"})");  // default_duration_s: 10 s
  executor.cancel(second);
  CHECK(executor.status(second).state == AURA_RUN_CANCELLED);
  const auto reports = services.run_reports();
  REQUIRE(reports.size() == 2);
  CHECK(reports[0].state == AURA_RUN_SUCCEEDED);
  CHECK(reports[1].run == second);
  CHECK(reports[1].state == AURA_RUN_CANCELLED);
  CHECK_THROWS_AS(executor.status(77), PluginCallError);
}
