// A run of the shelf_planned test task through aura-host's run (issue #20): a timer rule
// starts sweep_planned, whose movej(right_of_shelf, plan=true) the prog executor plans round
// the shelf board with OMPL. The run's outputs carry the plan: evidence.jsonl holds a
// motion_planned event from prog with the waypoints (joint space, start first), the
// fingertip points, the length and the planning time, naming the run and the skill that
// decisions.jsonl shows being started, and the skill succeeds (summary.json).
#include <catch2/catch.hpp>

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "aura/host/host_run.hpp"
#include "temp_dir.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

TEST_CASE("a run of shelf_planned: the planned path is an event of the run's outputs, with the skill run") {
  aura::test::TempDir dir;
  const fs::path out = dir.path() / "run";
  aura::host::HostRunOptions o;
  o.task_dir = fs::path(AURA_SOURCE_DIR) / "tests/fixtures/tasks/shelf_planned";
  const json rule = json::array({{{"id", "go"}, {"on", "timer"}, {"after_s", 0.5}, {"decision", "EXECUTE_ACTION"},
                                  {"skill", "sweep_planned"}}});
  o.overrides = {"reactive_rules=" + rule.dump()};
  o.plugin_paths = {fs::path(AURA_BINARY_DIR) / "lib/aura/plugins"};
  o.run.out_dir = out;
  o.run.source = "pattern:64x48@10:40";
  std::ostringstream stdout_text, stderr_text;
  const int rc = aura::host::run_task(o, stdout_text, stderr_text);
  INFO(stdout_text.str() << stderr_text.str());
  REQUIRE(rc == 0);

  std::vector<json> planned;
  std::ifstream evidence(out / "evidence.jsonl");
  for (std::string line; std::getline(evidence, line);) {
    const json row = json::parse(line);
    if (row["source"] != "prog") continue;
    for (const auto& e : row["patch"].value("events", json::array()))
      if (e.value("type", "") == "motion_planned") planned.push_back(e);
  }
  REQUIRE(planned.size() == 1);
  const json& e = planned[0];
  INFO(e.dump());
  CHECK(e["skill"] == "sweep_planned");
  CHECK(e["line"] == 5);
  CHECK(e["instruction"] == "movej(right_of_shelf, plan=true)");
  REQUIRE(e["waypoints"].size() >= 3);
  CHECK(e["tcp_m"].size() == e["waypoints"].size());
  CHECK(e["waypoints"].front()[0].get<double>() == Approx(-0.8));  // left_of_shelf
  CHECK(e["waypoints"].back()[0].get<double>() == Approx(0.8));    // right_of_shelf
  CHECK(e["length_rad"].get<double>() > 1.6);
  CHECK(e["planning_time_s"].get<double>() > 0.0);
  CHECK(e["scene"] == "collision_scene.json");

  // The decision that started the skill, and the skill run the event names.
  bool decided = false;
  std::ifstream decisions(out / "decisions.jsonl");
  for (std::string line; std::getline(decisions, line);)
    decided = decided || line.find("sweep_planned") != std::string::npos;
  CHECK(decided);
  json summary;
  std::ifstream(out / "summary.json") >> summary;
  REQUIRE(!summary["skills"].empty());
  CHECK(summary["skills"][0]["skill"] == "sweep_planned");
  CHECK(summary["skills"][0]["state"] == "succeeded");
}
