// Speed and separation monitoring end to end through the workspace twin (issue #20): tea
// preparation with a twin script whose person reaches with the right hand into the arm's
// path while it brings the water bottle. The twin's human_keypoints events become
// extensions.human_keypoints evidence (sim_poses); the prog executor measures them against
// the simulated arm every control period, scales its speed, then stops it; when the hand
// goes back the arm resumes and finishes the skill. (The rest of the task is not waited for:
// the twin's person keeps working at the kettle while the robot closes its lid, and with
// these distances the arm stays stopped there as long as the hand does; the twin's person
// does not yield to the robot.) The run's evidence.jsonl shows the
// speed change and the stop with their distances, keypoint and link.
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

namespace {

const fs::path kTask = fs::path(AURA_SOURCE_DIR) / "tasks/tea_preparation";

// The separation block of the run. The cell is tight: the resting person's hands are
// 0.14-0.25 m from the arm at home and at the counter, so the distances are small. S_p at
// rest = 0.1 * (0.2 + 0.1) + 0.01 + 0 + 0.01 + 0 = 0.05 m (+ 0.2 v_r while the arm moves
// toward the person), scaling within S_p + 0.05 m, resuming beyond S_p + 0.02 m.
json separation() {
  return {{"keypoints", "extensions.human_keypoints"},
          {"human_speed_mps", 0.1},
          {"reaction_time_s", 0.2},
          {"stopping_time_s", 0.1},
          {"stopping_distance_m", 0.01},
          {"intrusion_m", 0.0},
          {"human_uncertainty_m", 0.01},
          {"robot_uncertainty_m", 0.0},
          {"warning_margin_m", 0.05},
          {"min_speed_fraction", 0.2},
          {"fraction_step", 0.1},
          {"resume_margin_m", 0.02},
          {"auto_resume", true},
          {"max_keypoint_age_s", 0.5},
          {"when_unobserved", "stop"},
          {"tool", {{"length_m", 0.16}, {"radius_m", 0.05}}}};
}

// tea_preparation's twin.json with the person's keypoints and one reach: 6 s after
// bring_water_bottle starts (the arm is at the shelf then), the right hand goes in 2 s to a
// point just below the way the tool takes from the shelf to the counter (its flange passes
// (-0.44, -0.31, 0.30) 9 s after the start at full speed), stays 3 s and comes back.
fs::path reaching_script(const fs::path& dir) {
  json script;
  std::ifstream(kTask / "twin.json") >> script;
  script["keypoints"] = {{"shoulder_z_m", 0.35},
                         {"hand_z_m", 0.05},
                         {"reaches",
                          {{{"skill", "bring_water_bottle"},
                            {"after_s", 6.0},
                            {"approach_s", 2.0},
                            {"hold_s", 3.0},
                            {"hand", 1},
                            {"to_m", {-0.44, -0.30, 0.18}}}}}};
  const fs::path file = dir / "twin.json";
  std::ofstream(file) << script.dump(2);
  return file;
}

}  // namespace

TEST_CASE("a person reaching into the arm's path: the twin run scales the speed, then stops the arm, with distances") {
  aura::test::TempDir dir;
  const fs::path out = dir.path() / "run";
  aura::host::HostRunOptions o;
  o.task_dir = kTask;
  // 40 s of media (200 cycles at 5 fps): the reach and bring_water_bottle's end.
  o.overrides = {"workflow_config.monitors.perception.enabled=false", "workflow_config.monitors.intent.enabled=false",
                 "workflow_config.loop.max_cycles=200",
                 "workflow_config.skill_executors.prog.config.separation=" + separation().dump()};
  o.plugin_paths = {fs::path(AURA_BINARY_DIR) / "lib/aura/plugins"};
  o.run.out_dir = out;
  o.intent = "oracle";  // the twin's step states: the case is about separation, not intent
  std::ostringstream said;
  aura::host::use_default_run(o, 0.0, said);
  o.run.source = "twin:fps=5,script=" + reaching_script(dir.path()).string();
  std::ostringstream stdout_text, stderr_text;
  const int rc = aura::host::run_task(o, stdout_text, stderr_text);
  INFO(stdout_text.str() << stderr_text.str());
  REQUIRE(rc == 0);

  std::vector<json> events;
  bool keypoints = false;
  std::ifstream evidence(out / "evidence.jsonl");
  for (std::string line; std::getline(evidence, line);) {
    const json row = json::parse(line);
    keypoints = keypoints || (row["source"] == "sim_poses" && row["patch"].contains("extensions") &&
                              row["patch"]["extensions"].contains("human_keypoints"));
    if (row["source"] != "prog") continue;
    for (const auto& e : row["patch"].value("events", json::array()))
      if (e.value("type", "").rfind("separation_", 0) == 0) events.push_back(e);
  }
  CHECK(keypoints);
  INFO(json(events).dump(1));
  // In order: a reduced speed inside the warning distance, then the stop inside the
  // protective distance, each with its distance, the keypoint and the arm's link, then the
  // resume once the hand is back.
  std::size_t scaled = events.size(), stopped = events.size(), resumed = events.size();
  for (std::size_t i = 0; i < events.size(); ++i) {
    const json& e = events[i];
    if (scaled == events.size() && e["type"] == "separation_speed" && e["fraction"].get<double>() < 1.0) scaled = i;
    if (stopped == events.size() && e["type"] == "separation_stop") stopped = i;
    if (stopped < i && resumed == events.size() && e["type"] == "separation_resume") resumed = i;
  }
  REQUIRE(scaled < stopped);
  REQUIRE(stopped < resumed);
  const json& s = events[scaled];
  CHECK(s["distance_m"].get<double>() < s["warning_distance_m"].get<double>());
  CHECK(s["distance_m"].get<double>() >= s["protective_distance_m"].get<double>());
  CHECK(s["keypoint"].is_string());
  CHECK(s["link"].is_string());
  CHECK(s["skill"] == "bring_water_bottle");
  const json& t = events[stopped];
  CHECK(t["distance_m"].get<double>() < t["protective_distance_m"].get<double>());
  CHECK(t["fraction"] == 0.0);
  CHECK(t["keypoint"] == "right_wrist");
  CHECK(t["skill"] == "bring_water_bottle");
  // The arm resumed and finished the skill the reach interrupted.
  json summary;
  std::ifstream(out / "summary.json") >> summary;
  REQUIRE(!summary["skills"].empty());
  CHECK(summary["skills"][0]["skill"] == "bring_water_bottle");
  CHECK(summary["skills"][0]["state"] == "succeeded");
}
