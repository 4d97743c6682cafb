// Interrupting a skill (issue #23), through the runtime with the real hybrid_bt engine
// (bt-only) and the timed test executor over generated frames, offline:
//  - the counter monitor completes "observe" at frame 60 (t = 2 s) and the engine
//    dispatches "wave" (3 s);
//  - a reactive timer rule asks for "urgent" at t = 3 s.
// An interruptible wave is cancelled through the executor's cancel in that cycle and
// urgent starts at once; a non-interruptible wave finishes first and urgent starts after it.
#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "aura/plugin/registry.hpp"
#include "aura/runtime/runtime.hpp"
#include "aura/task/loader.hpp"
#include "temp_dir.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

json read_json(const fs::path& file) {
  std::ifstream in(file);
  return json::parse(in);
}

void write_json(const fs::path& file, const json& value) { std::ofstream(file) << value.dump(2); }

std::vector<json> jsonl(const fs::path& file) {
  std::vector<json> rows;
  std::ifstream in(file);
  for (std::string line; std::getline(in, line);) rows.push_back(json::parse(line));
  return rows;
}

// The runtime test task with hybrid_bt (bt-only), the skill "urgent" and the timer rule.
fs::path interrupt_task(const aura::test::TempDir& dir, bool wave_interruptible) {
  const fs::path copy = dir.path() / "task";
  fs::copy(RUNTIME_TEST_TASK_DIR, copy, fs::copy_options::recursive);
  json skills = read_json(copy / "robot_skills.json");
  skills["skills"][0]["interruptible"] = wave_interruptible;
  skills["skills"].push_back({{"id", "urgent"},
                              {"category", "utility"},
                              {"description", "Something that cannot wait."},
                              {"executor", "timed"},
                              {"estimated_duration_s", 3.0}});
  write_json(copy / "robot_skills.json", skills);
  json profile = read_json(copy / "task_profile.json");
  for (auto& m : profile["workflow_config"]["monitors"])
    if (m["name"] == "sleepy") m["enabled"] = false;
  profile["workflow_config"]["decision_engine"] = {{"plugin", "hybrid_bt"}, {"mode", "bt-only"}};
  profile["reactive_rules"] = json::array(
      {{{"id", "urgent_now"}, {"on", "timer"}, {"after_s", 3.0}, {"decision", "EXECUTE_ACTION"}, {"skill", "urgent"}}});
  write_json(copy / "task_profile.json", profile);
  return copy;
}

fs::path run(const fs::path& task_dir, const fs::path& out) {
  const aura::task::Task task = aura::task::load_task(task_dir);
  aura::plugin::Registry registry(aura::plugin::SearchPath::standard(
      task_dir, {RUNTIME_TEST_PLUGIN_DIR, AURA_BINARY_DIR "/lib/aura/plugins"}, "", {}));
  aura::runtime::RunOptions options;
  options.source = "pattern:64x48@30:9";
  options.out_dir = out;
  aura::runtime::Runtime runtime(task, options, registry);
  const auto result = runtime.run();
  REQUIRE(result.error.empty());
  return out;
}

const json* find_run(const json& summary, const std::string& skill) {
  for (const auto& run : summary["skills"])
    if (run["skill"] == skill) return &run;
  return nullptr;
}

bool has_event(const fs::path& out, const std::string& type) {
  for (const auto& row : jsonl(out / "evidence.jsonl"))
    if (row["patch"].contains("events"))
      for (const auto& e : row["patch"]["events"])
        if (e.value("type", "") == type) return true;
  return false;
}

}  // namespace

TEST_CASE("a reactive rule interrupts an interruptible skill", "[runtime][interruptible]") {
  aura::test::TempDir dir;
  const fs::path out = run(interrupt_task(dir, true), dir.path() / "out");
  const json summary = read_json(out / "summary.json");
  INFO(summary["skills"].dump(2));
  const json* wave = find_run(summary, "wave");
  const json* urgent = find_run(summary, "urgent");
  REQUIRE(wave);
  REQUIRE(urgent);
  CHECK((*wave)["state"] == "cancelled");
  CHECK((*wave)["message"].get<std::string>().find("interrupted by reactive:urgent_now") != std::string::npos);
  CHECK((*wave)["end"].get<double>() == Approx(3.0).margin(0.05));
  CHECK((*urgent)["start"].get<double>() == Approx((*wave)["end"].get<double>()));
  CHECK(has_event(out, "skill_interrupted"));
  // The decision that did it names the run, and the executor's cancel came.
  const auto decisions = jsonl(out / "decisions.jsonl");
  const auto it = std::find_if(decisions.begin(), decisions.end(),
                               [](const json& d) { return d["decision"] == "EXECUTE_ACTION" && d["action"] == "urgent"; });
  REQUIRE(it != decisions.end());
  CHECK((*it)["interrupts"] == "wave");
  CHECK((*it)["source"] == "reactive:urgent_now");
  // The runtime published who started the run the engine weighed, and the executor's cancel came.
  bool cancelled = false, started_by = false;
  for (const auto& row : jsonl(out / "evidence.jsonl")) {
    const json& patch = row["patch"];
    if (!patch.contains("extensions")) continue;
    cancelled = cancelled || patch["extensions"].contains("rt_executor");
    if (patch["extensions"].contains("skills") && patch["extensions"]["skills"].contains("wave"))
      started_by = started_by || patch["extensions"]["skills"]["wave"].value("started_by", "") == "auto:wave";
  }
  CHECK(cancelled);
  CHECK(started_by);
}

TEST_CASE("a non-interruptible skill finishes before the reactive rule's skill", "[runtime][interruptible]") {
  aura::test::TempDir dir;
  const fs::path out = run(interrupt_task(dir, false), dir.path() / "out");
  const json summary = read_json(out / "summary.json");
  INFO(summary["skills"].dump(2));
  const json* wave = find_run(summary, "wave");
  const json* urgent = find_run(summary, "urgent");
  REQUIRE(wave);
  REQUIRE(urgent);
  CHECK((*wave)["state"] == "succeeded");
  CHECK((*urgent)["start"].get<double>() >= (*wave)["end"].get<double>());
  CHECK_FALSE(has_event(out, "skill_interrupted"));
}
