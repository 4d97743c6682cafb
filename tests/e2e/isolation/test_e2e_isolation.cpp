// A faulty third-party monitor, process-isolated, in the hand-layup default run on the
// twin (the real perception, replay, hybrid engine and prog executor on the simulated
// robot). For each fault -- SIGSEGV, abort(), a hang past the deadline, a leak past the
// memory limit -- the run completes, the faults and restarts are in summary.json up to
// max_restarts, the monitor's evidence reached evidence.jsonl, every JSONL output parses,
// and where the monitor is safety_critical the robot was stopped once per degradation and
// held while it lasted: no skill started from the last degradation (no restart left) on.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "temp_dir.hpp"
#include "twin_task_run.hpp"

namespace fs = std::filesystem;

namespace {

// hand_layup with `monitor` appended to its monitors.
fs::path task_with(const fs::path& dir, const nlohmann::json& monitor) {
  return aura::test::task_with(dir, [&](nlohmann::json& w) { w["monitors"].push_back(monitor); });
}

// Every line of every .jsonl file under `dir` is a JSON object; the number of lines.
std::size_t check_jsonl(const fs::path& dir) {
  std::size_t lines = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() != ".jsonl") continue;
    std::ifstream in(e.path());
    std::string line;
    while (std::getline(in, line)) {
      INFO(e.path().filename().string() << ": " << line);
      const auto parsed = nlohmann::json::parse(line, nullptr, false);
      CHECK(parsed.is_object());
      ++lines;
    }
  }
  return lines;
}

// The times of the runtime's skill_started events in evidence.jsonl.
std::vector<double> skill_starts(const fs::path& evidence) {
  std::vector<double> out;
  std::ifstream in(evidence);
  std::string line;
  while (std::getline(in, line)) {
    const auto row = nlohmann::json::parse(line, nullptr, false);
    if (!row.is_object() || row.value("source", "") != "runtime") continue;
    for (const auto& e : row["patch"].value("events", nlohmann::json::array()))
      if (e.value("type", "") == "skill_started") out.push_back(row["t"].get<double>());
  }
  return out;
}


struct Case {
  std::string plugin;
  nlohmann::json config;
  nlohmann::json isolation;
  bool safety_critical;
  std::string fault;  // what every fault says
};

}  // namespace

TEST_CASE("a faulty isolated monitor in a full twin run: the run completes, restarts are recorded") {
  const nlohmann::json base = {{"mode", "process"}, {"max_restarts", 2}, {"restart_backoff_s", 0.01}};
  auto with = [&](nlohmann::json extra) {
    nlohmann::json iso = base;
    iso.update(extra);
    return iso;
  };
  const std::vector<Case> cases = {
      {"fixture_segv", {{"after_frames", 3}}, base, true, "SIGSEGV"},
      {"fixture_abort", {{"after_frames", 3}}, base, false, "SIGABRT"},
      {"fixture_hang", {{"after_frames", 3}}, with({{"deadline_s", 0.5}}), true, "deadline of 0.50 s"},
      {"fixture_leak", {{"after_frames", 100000}, {"leak_mb", 32}}, with({{"memory_limit_mb", 200}}), false,
       "over its memory_limit_mb of 200.00"},
  };
  for (const Case& c : cases) {
    INFO(c.plugin);
    aura::test::TempDir dir;
    const nlohmann::json monitor = {{"name", "faulty"},     {"plugin", c.plugin},
                                    {"isolation", c.isolation}, {"safety_critical", c.safety_critical},
                                    {"config", c.config}};
    const fs::path out = dir.path() / "out";
    const aura::test::TwinOutcome r = aura::test::twin_run(task_with(dir.path(), monitor), out);
    INFO(r.log);
    REQUIRE(r.rc == 0);
    CHECK(r.summary["stopped_by"] != "error");
    const auto& faulty = r.summary["monitors"]["faulty"];
    INFO(faulty.dump(2));
    const auto& iso = faulty["isolation"];
    CHECK(iso["restarts"] == 2);
    REQUIRE(iso["faults"].size() == 3);
    for (const auto& fault : iso["faults"]) CHECK(fault.get<std::string>().find(c.fault) != std::string::npos);
    CHECK(iso["gave_up"] == true);
    CHECK(faulty["degraded"] == true);
    CHECK(iso["degradations"] == 3);  // it recovered after each restart, then faulted again
    // The robot was stopped in the cycle of each degradation where the monitor is
    // safety-critical, and never for it otherwise.
    int monitor_stops = 0;
    for (const auto& stop : r.summary["safety"]["stops"])
      if (stop["origin"] == "monitor") {
        CHECK(stop["reason"].get<std::string>().find("safety-critical monitor 'faulty' is degraded") !=
              std::string::npos);
        ++monitor_stops;
      }
    CHECK(monitor_stops == (c.safety_critical ? 3 : 0));
    // A safety-critical monitor holds the robot from each degradation until its restart
    // succeeds; the last hold (no restart left) lasts to the end, so nothing starts after it.
    const auto& holds = r.summary["safety"]["holds"];
    INFO(holds.dump());
    if (c.safety_critical) {
      REQUIRE(holds.size() == 3);
      CHECK(holds[0]["until_t"].is_number());
      CHECK(holds[1]["until_t"].is_number());
      CHECK(holds[2]["until_t"].is_null());
      const double held_from = holds[2]["t"].get<double>();
      for (double t : skill_starts(out / "evidence.jsonl")) CHECK(t < held_from);  // often none: it faults early
    } else {
      CHECK(holds.empty());
      CHECK(!skill_starts(out / "evidence.jsonl").empty());  // the robot helped throughout
    }
    // The isolated monitor's evidence came back and was logged; every output parses.
    CHECK(aura::test::read_file(out / "evidence.jsonl").find("fixture_frame") != std::string::npos);
    CHECK(check_jsonl(out) > 0);
  }
}
