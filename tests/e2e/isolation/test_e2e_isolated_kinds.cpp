// Process isolation of skill executors and decision engines in a full twin run (the
// hand-layup default run: real perception, replay, hybrid engine and prog executor on the
// simulated robot).
//  - The real prog executor and hybrid_bt engine, isolated, decide and act exactly as
//    in-process: decisions.jsonl and evidence.jsonl are identical byte for byte.
//  - A faulty isolated executor (SIGSEGV, abort(), a hang past the deadline, a leak past
//    the memory limit) in place of prog: the run completes, every fault is a stop of the
//    robot (summary.json safety.stops origin "isolation", a robot_stop event) and a
//    plugin_fault event, the run it ended failed with the reason, restarts are counted.
//  - A faulty isolated engine in place of hybrid_bt: the run completes, each fault's cycle
//    decides WAIT with the reason in its trace, restarts are used up to max_restarts.
// Every JSONL output parses.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "temp_dir.hpp"
#include "twin_task_run.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using aura::test::task_with;
using aura::test::twin_run;

// Every line of a .jsonl file, parsed (each must be an object).
std::vector<json> rows(const fs::path& file) {
  std::vector<json> out;
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line)) {
    INFO(file.filename().string() << ": " << line);
    out.push_back(json::parse(line, nullptr, false));
    CHECK(out.back().is_object());
  }
  return out;
}

void check_all_jsonl(const fs::path& dir) {
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".jsonl") rows(e.path());
}

// The runtime's world events of `type` in evidence.jsonl.
std::vector<json> runtime_events(const fs::path& evidence, const std::string& type) {
  std::vector<json> out;
  for (const json& row : rows(evidence)) {
    if (row.value("source", "") != "runtime" || !row.contains("patch")) continue;
    for (const auto& e : row["patch"].value("events", json::array()))
      if (e.value("type", "") == type) out.push_back(e);
  }
  return out;
}

const json kIsolation = {{"mode", "process"}, {"max_restarts", 2}, {"restart_backoff_s", 0.01}};

json isolation_with(const json& extra) {
  json iso = kIsolation;
  iso.update(extra);
  return iso;
}

struct Fault {
  std::string name;    // fixture suffix
  json config;         // the fixture's
  json isolation;
  std::string reason;  // what every fault says
};

std::vector<Fault> faults(const char* count_key, int after) {
  return {
      {"segv", {{count_key, after}}, kIsolation, "SIGSEGV"},
      {"abort", {{count_key, after}}, kIsolation, "SIGABRT"},
      {"hang", {{count_key, after}}, isolation_with({{"deadline_s", 0.5}}), "deadline of 0.50 s"},
      {"leak", {{count_key, 100000}, {"leak_mb", 64}}, isolation_with({{"memory_limit_mb", 200}}),
       "over its memory_limit_mb of 200.00"},
  };
}

}  // namespace

TEST_CASE("the prog executor and the hybrid engine, isolated, act exactly as in-process") {
  aura::test::TempDir dir;
  const aura::test::TwinOutcome local = twin_run(task_with(dir.path() / "local", [](json&) {}), dir.path() / "local/out");
  const aura::test::TwinOutcome isolated = twin_run(task_with(dir.path() / "isolated",
                                              [](json& w) {
                                                w["skill_executors"][0]["isolation"] = "process";
                                                w["decision_engine"]["isolation"] = "process";
                                              }),
                                    dir.path() / "isolated/out");
  INFO(isolated.log);
  REQUIRE(local.rc == 0);
  REQUIRE(isolated.rc == 0);
  const std::string decisions = aura::test::read_file(dir.path() / "local/out/decisions.jsonl");
  CHECK(decisions.find("EXECUTE_ACTION") != std::string::npos);  // the robot helped
  CHECK(aura::test::read_file(dir.path() / "isolated/out/decisions.jsonl") == decisions);
  CHECK(aura::test::read_file(dir.path() / "isolated/out/evidence.jsonl") ==
        aura::test::read_file(dir.path() / "local/out/evidence.jsonl"));
  CHECK(isolated.summary["skills"] == local.summary["skills"]);
  CHECK(!local.summary["skills"].empty());
  const json& iso = isolated.summary["isolation"];
  CHECK(iso["prog"]["kind"] == "skill_executor");
  CHECK(iso["prog"]["faults"].empty());
  CHECK(iso["hybrid_bt"]["kind"] == "decision_engine");
  CHECK(iso["hybrid_bt"]["restarts"] == 0);
  CHECK(local.summary["isolation"].empty());
}

TEST_CASE("a faulty isolated skill executor in a full twin run: each fault stops the robot, the run completes") {
  for (const Fault& f : faults("after_calls", 4)) {
    INFO(f.name);
    aura::test::TempDir dir;
    const fs::path task = task_with(dir.path(), [&](json& w) {
      w["skill_executors"] = json::array(
          {{{"name", "prog"}, {"plugin", "fixture_executor_" + f.name}, {"isolation", f.isolation}, {"config", f.config}}});
    });
    const fs::path out = dir.path() / "out";
    const aura::test::TwinOutcome r = twin_run(task, out);
    INFO(r.log);
    REQUIRE(r.rc == 0);
    CHECK(r.summary["stopped_by"] != "error");
    const json& iso = r.summary["isolation"]["prog"];
    INFO(iso.dump(2));
    REQUIRE(!iso["faults"].empty());
    for (const auto& fault : iso["faults"]) CHECK(fault.get<std::string>().find(f.reason) != std::string::npos);
    // Each fault but the last was followed by a restart.
    CHECK(iso["restarts"].get<std::size_t>() + (iso["down"].get<bool>() ? 1 : 0) == iso["faults"].size());
    // Every fault is a stop of the robot, in summary.json and as a world event.
    std::size_t stops = 0;
    for (const auto& stop : r.summary["safety"]["stops"])
      if (stop["origin"] == "isolation") {
        CHECK(stop["reason"].get<std::string>().find("skill executor 'prog' faulted: ") != std::string::npos);
        ++stops;
      }
    CHECK(stops == iso["faults"].size());
    CHECK(runtime_events(out / "evidence.jsonl", "robot_stop").size() >= stops);
    CHECK(runtime_events(out / "evidence.jsonl", "plugin_fault").size() == iso["faults"].size());
    // The executor worked between faults, and a run a status call faulted in ended failed
    // with the reason (a fault in start -- the leak is measured after the call -- refuses
    // the start instead: no run began).
    CHECK(aura::test::read_file(out / "evidence.jsonl").find("fixture_run") != std::string::npos);
    std::size_t status_faults = 0, failed_with_reason = 0;
    for (const auto& fault : iso["faults"])
      if (fault.get<std::string>().find("status") != std::string::npos) ++status_faults;
    for (const auto& skill : r.summary["skills"])
      if (skill["state"] == "failed" && skill["message"].get<std::string>().find(f.reason) != std::string::npos)
        ++failed_with_reason;
    CHECK(failed_with_reason == status_faults);
    check_all_jsonl(out);
  }
}

TEST_CASE("a faulty isolated decision engine in a full twin run: WAIT while it is down, the run completes") {
  for (const Fault& f : faults("after_decides", 3)) {
    INFO(f.name);
    aura::test::TempDir dir;
    const fs::path task = task_with(dir.path(), [&](json& w) {
      w["decision_engine"] = {{"name", "engine"}, {"plugin", "fixture_engine_" + f.name}, {"isolation", f.isolation},
                              {"config", f.config}};
    });
    const fs::path out = dir.path() / "out";
    const aura::test::TwinOutcome r = twin_run(task, out);
    INFO(r.log);
    REQUIRE(r.rc == 0);
    const json& iso = r.summary["isolation"]["engine"];
    INFO(iso.dump(2));
    CHECK(iso["kind"] == "decision_engine");
    REQUIRE(iso["faults"].size() == 3);  // decisions come every cycle: every restart is used
    CHECK(iso["restarts"] == 2);
    CHECK(iso["gave_up"] == true);
    for (const auto& fault : iso["faults"]) CHECK(fault.get<std::string>().find(f.reason) != std::string::npos);
    // The engine's own decisions, then the runtime's WAIT naming the fault.
    std::size_t own = 0, failed = 0;
    for (const json& row : rows(out / "decisions.jsonl")) {
      CHECK(row["decision"] == "WAIT");
      const std::string trace = row["trace"].dump();
      if (trace.find("fixture decide") != std::string::npos) ++own;
      if (trace.find("runtime: the engine failed") != std::string::npos) ++failed;
    }
    // Three per process (the fault comes on the fourth), but a leak's process faults when
    // its resident size passes the limit, earlier under a sanitizer: at least one each.
    if (f.name == "leak") CHECK(own >= 3);
    else CHECK(own == 9);
    CHECK(failed >= 3);
    CHECK(runtime_events(out / "evidence.jsonl", "plugin_fault").size() == 3);
    CHECK(runtime_events(out / "evidence.jsonl", "robot_stop").empty());  // an engine's fault stops nothing
    check_all_jsonl(out);
  }
}
