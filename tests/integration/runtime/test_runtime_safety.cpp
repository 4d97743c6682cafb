// Safety within one cycle (issue #18), with test plugins over generated frames:
//  - a monitor that writes only a state variable (no event) gets ABORT and the stop in the
//    cycle that carried the evidence, offline and live at 30 fps;
//  - a monitor hung mid-skill in a live run: the watchdog stops the robot within its
//    deadline, an operator stop sent during the hang takes effect at once, the cycle
//    leaves the monitor out after its deadline and goes on;
//  - SIGTERM ends aura-host while a call hangs: robot stopped, outputs written, exit 1.
#include <catch2/catch.hpp>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "aura/plugin/registry.hpp"
#include "aura/runtime/runtime.hpp"
#include "aura/task/loader.hpp"
#include "temp_dir.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// A frame of the hand-layup twin (10 fps, seed 7) at which the robot is carrying the
// hardener bottle (move_hardener_to_workplace runs from t = 28.5 s).
constexpr int kTwinHazardFrame = 400;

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

// The runtime test task with the state variable operator_sudden_motion, the safety rule
// over it, the hazard monitor and `extra` monitors; `edit` may change the profile further.
fs::path safety_task(const aura::test::TempDir& dir, const json& extra_monitors,
                     const std::function<void(json&)>& edit = [](json&) {}) {
  const fs::path copy = dir.path() / "task";
  fs::copy(RUNTIME_TEST_TASK_DIR, copy, fs::copy_options::recursive);
  json schema = read_json(copy / "state_schema.json");
  schema["variables"]["operator_sudden_motion"] = {
      {"type", "boolean"}, {"default", false}, {"description", "The wrist IMU saw a sudden motion."}};
  write_json(copy / "state_schema.json", schema);
  json profile = read_json(copy / "task_profile.json");
  json& monitors = profile["workflow_config"]["monitors"];
  for (auto& m : monitors)
    if (m["name"] == "sleepy") m["enabled"] = false;
  for (const auto& m : extra_monitors) monitors.push_back(m);
  profile["safety_rules"] = json::array({{{"id", "sudden_motion"},
                                          {"condition", "operator_sudden_motion == true"},
                                          {"message", "the operator moved suddenly"},
                                          {"decision", "ABORT"}}});
  edit(profile);
  write_json(copy / "task_profile.json", profile);
  return copy;
}

struct Run {
  aura::runtime::RunResult result;
  fs::path out;
};

Run run(const fs::path& task_dir, aura::runtime::RunOptions options, const fs::path& out,
        const std::function<void(aura::runtime::Runtime&)>& during = {}) {
  const aura::task::Task task = aura::task::load_task(task_dir);
  aura::plugin::Registry registry(aura::plugin::SearchPath::standard(task_dir, {RUNTIME_TEST_PLUGIN_DIR}, "", {}));
  options.out_dir = out;
  aura::runtime::Runtime runtime(task, options, registry);
  std::thread helper;
  if (during) helper = std::thread([&] { during(runtime); });
  Run r{runtime.run(), out};
  if (helper.joinable()) helper.join();
  return r;
}

// The first evidence row of `source` whose patch has extensions.<ext>.<key>; its value.
std::optional<std::int64_t> extension_value(const fs::path& out, const std::string& ext, const std::string& key) {
  for (const auto& row : jsonl(out / "evidence.jsonl")) {
    const json& patch = row["patch"];
    if (patch.contains("extensions") && patch["extensions"].contains(ext) && patch["extensions"][ext].contains(key))
      return patch["extensions"][ext][key].get<std::int64_t>();
  }
  return std::nullopt;
}

void check_abort_in_the_evidence_cycle(const Run& r) {
  const auto decisions = jsonl(r.out / "decisions.jsonl");
  const auto abort = std::find_if(decisions.begin(), decisions.end(),
                                  [](const json& d) { return d["decision"] == "ABORT"; });
  REQUIRE(abort != decisions.end());
  INFO(abort->dump());
  CHECK((*abort)["origin"] == "safety_guard");
  CHECK((*abort)["rule"] == "sudden_motion");
  const json& cause = (*abort)["cause"];
  CHECK(cause["trigger"] == "safety");
  CHECK(cause["field"] == "operator_sudden_motion");
  CHECK(cause["source"] == "hazard");
  // Received in the cycle that stopped the robot, and applied in it.
  CHECK(cause["cycle"] == (*abort)["cycle"]);
  CHECK(cause["applied_cycle"] == (*abort)["cycle"]);
  CHECK((*abort)["trace"][1].get<std::string>().find("run 'wave' cancelled") != std::string::npos);

  // The run was cancelled at that moment, not later.
  const json summary = read_json(r.out / "summary.json");
  REQUIRE(summary["skills"].size() == 1);
  CHECK(summary["skills"][0]["state"] == "cancelled");
  CHECK(summary["skills"][0]["end"].get<double>() == Approx((*abort)["t"].get<double>()));
  const json& safety = summary["safety"];
  REQUIRE(safety["stops"].size() == 1);
  CHECK(safety["stops"][0]["origin"] == "safety");
  CHECK(safety["stops"][0]["latency_cycles"] == 0);
  CHECK(safety["latency"]["cycles"]["max"] == 0);
  REQUIRE(summary["timing"]["safety"]["each_ms"].size() == 1);
  CHECK(summary["timing"]["safety"]["stop_latency_ms"]["max"].get<double>() >= 0.0);
  // The executor's cancel (its stand-in for the backend's stop) came in that cycle too.
  CHECK(extension_value(r.out, "rt_executor", "cancelled_ns").has_value());
}

}  // namespace

TEST_CASE("a state variable alone stops the robot in the cycle that carried it: offline") {
  aura::test::TempDir dir;
  const fs::path task = safety_task(dir, json::array({{{"name", "hazard"}, {"plugin", "rt_hazard"},
                                                       {"config", {{"at_frame", 100}}}}}));
  aura::runtime::RunOptions options;
  options.source = "pattern:64x48@30:6";
  const Run r = run(task, options, dir.path() / "out");
  CHECK(r.result.stopped_by == "source_end");
  check_abort_in_the_evidence_cycle(r);
  // Frame 100 is t = 3.333 s; the wave ran from t = 2 (frame 60) for 3 s.
  const auto decisions = jsonl(r.out / "decisions.jsonl");
  for (const auto& d : decisions)
    if (d["decision"] == "ABORT") CHECK(d["t"].get<double>() == Approx(100.0 / 30.0));

  // Offline, the stop and its record are deterministic: a second run writes the same
  // (evidence.jsonl differs only by the test executor's wall-clock stamp of its cancel).
  const Run again = run(task, options, dir.path() / "again");
  for (const char* file : {"decisions.jsonl", "predicted_track.json"}) {
    INFO(file);
    std::ifstream a(r.out / file), b(again.out / file);
    const std::string ta((std::istreambuf_iterator<char>(a)), {}), tb((std::istreambuf_iterator<char>(b)), {});
    CHECK(ta == tb);
  }
  json sa = read_json(r.out / "summary.json"), sb = read_json(again.out / "summary.json");
  sa.erase("timing");
  sb.erase("timing");
  CHECK(sa == sb);
}

TEST_CASE("a state variable alone stops the robot in the cycle that carried it: live at 30 fps") {
  aura::test::TempDir dir;
  const fs::path task = safety_task(dir, json::array({{{"name", "hazard"}, {"plugin", "rt_hazard"},
                                                       {"config", {{"at_frame", 100}}}}}));
  aura::runtime::RunOptions options;
  options.source = "pattern:64x48@30:5";
  options.clock = aura::runtime::ClockMode::live;
  const Run r = run(task, options, dir.path() / "out");
  check_abort_in_the_evidence_cycle(r);
}

TEST_CASE("the digest covers every field a rule reads, so the engine runs in the cycle it changes") {
  // Without any event or timer (decide_every_s far away), a change of the rule's variable
  // alone makes the engine run: the decision row's cause names it.
  aura::test::TempDir dir;
  const fs::path task = safety_task(dir, json::array({{{"name", "hazard"}, {"plugin", "rt_hazard"},
                                                       {"config", {{"at_frame", 100}}}}}),
                                    [](json& p) { p["safety_rules"][0]["decision"] = "WAIT"; });
  aura::runtime::RunOptions options;
  options.source = "pattern:64x48@30:5";
  options.decide_every_s = 1000.0;
  const Run r = run(task, options, dir.path() / "out");
  bool seen = false;
  for (const auto& d : jsonl(r.out / "decisions.jsonl")) {
    if (d["cause"].value("field", "") != "operator_sudden_motion") continue;
    seen = true;
    CHECK(d["cause"]["trigger"] == "digest");
    CHECK(d["t"].get<double>() == Approx(100.0 / 30.0));
  }
  CHECK(seen);
}

TEST_CASE("a monitor hung mid-skill: the watchdog stops the robot within its deadline, the cycle goes on") {
  aura::test::TempDir dir;
  const fs::path task = safety_task(
      dir, json::array({{{"name", "hang"}, {"plugin", "rt_hanging"}, {"config", {{"at_frame", 90}, {"hang_s", 6.0}}}}}),
      [](json& p) {
        p["workflow_config"]["loop"]["watchdog_s"] = 0.3;
        p["workflow_config"]["loop"]["monitor_deadline_s"] = 4.0;
      });
  aura::runtime::RunOptions options;
  options.source = "pattern:64x48@30:10";
  options.clock = aura::runtime::ClockMode::live;
  const Run r = run(task, options, dir.path() / "out");
  CHECK(r.result.stopped_by == "source_end");
  CHECK(r.result.hung_monitors.empty());  // the 6 s call returned before the end

  const json summary = read_json(r.out / "summary.json");
  INFO(summary["safety"].dump());
  REQUIRE(summary["safety"]["stops"].size() >= 1);
  const json& stop = summary["safety"]["stops"][0];
  CHECK(stop["origin"] == "watchdog");
  CHECK(stop["skill"] == "wave");
  CHECK(stop["reason"].get<std::string>().find("monitor 'hang' on_frame") != std::string::npos);
  // Stopped within the watchdog's deadline of the hang's start (plus its 10 ms check period
  // and a loaded machine's scheduling), long before the call returned.
  const auto hang = extension_value(r.out, "rt_hanging", "hang_started_ns");
  const auto cancelled = extension_value(r.out, "rt_executor", "cancelled_ns");
  REQUIRE(hang);
  REQUIRE(cancelled);
  const double after_s = static_cast<double>(*cancelled - *hang) * 1e-9;
  CHECK(after_s >= 0.25);
  CHECK(after_s < 0.3 + 0.5);
  CHECK(summary["skills"][0]["state"] == "cancelled");
  // The cycle left the monitor out after its deadline and went on to the end.
  CHECK(summary["monitors"]["hang"]["degraded"] == true);
  CHECK(summary["monitors"]["hang"]["last_error"].get<std::string>().find("did not return within its deadline") !=
        std::string::npos);
  // Live frames that came during the 4 s the cycle waited were dropped; the rest were cycles.
  CHECK(summary["monitors"]["counter"]["calls"].get<int>() > 150);
  CHECK(summary["cycles"].get<int>() == summary["monitors"]["counter"]["calls"].get<int>());
  bool stop_event = false;
  for (const auto& row : jsonl(r.out / "evidence.jsonl"))
    if (row["source"] == "runtime" && row["patch"].contains("events") &&
        row["patch"]["events"][0].value("type", "") == "robot_stop")
      stop_event = row["patch"]["events"][0]["origin"] == "watchdog";
  CHECK(stop_event);
}

TEST_CASE("a safety-critical monitor is not switched off during a run; another one is") {
  aura::test::TempDir dir;
  const fs::path task = safety_task(dir, json::array(), [](json& p) {
    for (auto& m : p["workflow_config"]["monitors"])
      if (m["name"] == "counter") m["safety_critical"] = true;
  });
  aura::runtime::RunOptions options;
  options.source = "pattern:64x48@30:2";
  options.clock = aura::runtime::ClockMode::live;
  aura::runtime::CommandResult off, on;
  const Run r = run(task, options, dir.path() / "out", [&](aura::runtime::Runtime& runtime) {
    off = runtime.control().submit(aura::runtime::SetMonitorEnabled{"counter", false}).get();
    on = runtime.control().submit(aura::runtime::SetMonitorEnabled{"counter", true}).get();
  });
  CHECK_FALSE(off.ok);
  CHECK(off.code == "safety");
  CHECK(off.message ==
        "monitor 'counter' is safety_critical: it is not switched off during a run (the robot would move without it); "
        "turn it off in the profile");
  CHECK(on.ok);
  const json summary = read_json(r.out / "summary.json");
  CHECK(summary["monitors"]["counter"]["calls"].get<int>() >= summary["cycles"].get<int>() - 1);  // never off
}

TEST_CASE("an operator stop during a hang reaches the executor at once") {
  aura::test::TempDir dir;
  const fs::path marker = dir.path() / "hanging";
  const fs::path task = safety_task(
      dir,
      json::array({{{"name", "hang"},
                    {"plugin", "rt_hanging"},
                    {"config", {{"at_frame", 90}, {"hang_s", 4.0}, {"marker", marker.string()}}}}}),
      [](json& p) {
        p["workflow_config"]["loop"]["watchdog_s"] = 0;  // off: the operator is first
        p["workflow_config"]["loop"]["monitor_deadline_s"] = 3.0;
      });
  aura::runtime::RunOptions options;
  options.source = "pattern:64x48@30:8";
  options.clock = aura::runtime::ClockMode::live;
  aura::runtime::CommandResult answer;
  double answer_s = -1;
  const Run r = run(task, options, dir.path() / "out", [&](aura::runtime::Runtime& runtime) {
    for (int i = 0; i < 1000 && !fs::exists(marker); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    std::this_thread::sleep_for(std::chrono::milliseconds(100));  // inside the hang
    const auto start = std::chrono::steady_clock::now();
    answer = runtime.control().stop_now("operator", "test");
    answer_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  });
  CHECK(answer.ok);
  CHECK(answer.message == "stopped 'wave'");
  CHECK(answer_s >= 0.0);
  CHECK(answer_s < 0.5);  // the cycle was stuck for seconds (4 s); the stop did not wait for it
  const auto hang = extension_value(r.out, "rt_hanging", "hang_started_ns");
  const auto cancelled = extension_value(r.out, "rt_executor", "cancelled_ns");
  REQUIRE(hang);
  REQUIRE(cancelled);
  const double after_s = static_cast<double>(*cancelled - *hang) * 1e-9;
  CHECK(after_s < 1.0);  // during the 4 s hang
  const json summary = read_json(r.out / "summary.json");
  REQUIRE(summary["safety"]["stops"].size() == 1);
  CHECK(summary["safety"]["stops"][0]["origin"] == "operator");
  CHECK(summary["skills"][0]["state"] == "cancelled");
}

namespace {

struct SignalledRun {
  int status = 0;
  double exit_s = 0.0;  // from the signal to the exit
  std::string log;
  json summary;
};

// aura-host live on a pattern with the rt_hanging monitor, whose call on frame 90 takes
// `hang_s`; SIGTERM `signal_after_ms` into that call.
SignalledRun signal_during_call(const aura::test::TempDir& dir, double hang_s, int signal_after_ms) {
  const fs::path marker = dir.path() / "hanging";
  const fs::path task = safety_task(dir, json::array({{{"name", "hang"},
                                                       {"plugin", "rt_hanging"},
                                                       {"config", {{"at_frame", 90}, {"hang_s", hang_s},
                                                                   {"marker", marker.string()}}}}}),
                                    [](json& p) {
                                      p["workflow_config"]["loop"]["watchdog_s"] = 0;
                                      p["workflow_config"]["loop"]["monitor_deadline_s"] = 30.0;
                                    });
  const fs::path out = dir.path() / "out";
  const fs::path log = dir.path() / "aura-host.log";
  const pid_t child = fork();
  REQUIRE(child >= 0);
  if (child == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    const std::string task_arg = task.string(), out_arg = out.string();
    ::execl(AURA_HOST_EXE, AURA_HOST_EXE, "--task", task_arg.c_str(), "--plugin-path", RUNTIME_TEST_PLUGIN_DIR,
            "--source", "pattern:64x48@30:30", "--live", "--out", out_arg.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  for (int i = 0; i < 3000 && !fs::exists(marker); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  REQUIRE(fs::exists(marker));
  std::this_thread::sleep_for(std::chrono::milliseconds(signal_after_ms));
  const auto signalled = std::chrono::steady_clock::now();
  ::kill(child, SIGTERM);
  SignalledRun r;
  pid_t done = 0;
  for (int i = 0; i < 1000 && done == 0; ++i) {
    done = ::waitpid(child, &r.status, WNOHANG);
    if (done == 0) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (done == 0) {
    ::kill(child, SIGKILL);
    ::waitpid(child, &r.status, 0);
  }
  r.exit_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - signalled).count();
  std::ifstream log_in(log);
  r.log.assign(std::istreambuf_iterator<char>(log_in), std::istreambuf_iterator<char>());
  INFO(r.log);
  REQUIRE(done == child);
  r.summary = read_json(out / "summary.json");
  CHECK(fs::exists(out / "decisions.jsonl"));
  CHECK(fs::exists(out / "predicted_track.json"));
  return r;
}

bool signal_stopped(const json& summary, const std::string& skill) {
  for (const auto& stop : summary["safety"]["stops"])
    if (stop["origin"] == "signal" && stop["skill"] == skill) return true;
  return false;
}

}  // namespace

TEST_CASE("SIGTERM ends aura-host while a monitor call hangs: robot stopped, outputs written, exit 1") {
  aura::test::TempDir dir;
  const SignalledRun r = signal_during_call(dir, 15.0, 200);
  INFO(r.log);
  CHECK(r.exit_s < 5.0);  // not the 15 s the call hangs
  REQUIRE(WIFEXITED(r.status));
  CHECK(WEXITSTATUS(r.status) == 1);
  CHECK(r.summary["stopped_by"] == "signal");
  CHECK(r.summary["hung_monitors"] == json::array({"hang"}));
  CHECK(signal_stopped(r.summary, "wave"));
  CHECK(r.summary["skills"][0]["state"] == "cancelled");
}

TEST_CASE("SIGTERM during a monitor call that returns soon: the call ends, the monitor stops cleanly, exit 143") {
  aura::test::TempDir dir;
  const SignalledRun r = signal_during_call(dir, 0.4, 100);  // within the 1 s grace after the signal
  INFO(r.log);
  REQUIRE(WIFEXITED(r.status));
  CHECK(WEXITSTATUS(r.status) == 143);
  CHECK(r.summary["stopped_by"] == "signal");
  CHECK(r.summary["hung_monitors"] == json::array());
  CHECK(signal_stopped(r.summary, "wave"));  // the robot was stopped first, not after the call
  CHECK(r.summary["skills"][0]["state"] == "cancelled");
}

TEST_CASE("on the workspace twin: the state variable stops the hand-layup robot mid-skill in that cycle") {
  aura::test::TempDir dir;
  const fs::path task = dir.path() / "hand_layup";
  fs::copy(AURA_SOURCE_DIR "/tasks/hand_layup", task, fs::copy_options::recursive);
  fs::remove_all(task / "episodes");
  json schema = read_json(task / "state_schema.json");
  // Owned by the hazard monitor: the replay monitor (the twin's step states) leaves it alone.
  schema["variables"]["operator_sudden_motion"] = {{"type", "boolean"},
                                                   {"default", false},
                                                   {"owners", {"hazard"}},
                                                   {"description", "The wrist IMU saw a sudden motion."}};
  write_json(task / "state_schema.json", schema);
  json profile = read_json(task / "task_profile.json");
  profile["workflow_config"]["monitors"].push_back(
      {{"name", "hazard"}, {"plugin", "rt_hazard"}, {"config", {{"at_frame", kTwinHazardFrame}}}});
  profile["safety_rules"].push_back({{"id", "sudden_motion"},
                                     {"condition", "operator_sudden_motion == true"},
                                     {"message", "the operator moved suddenly"},
                                     {"decision", "ABORT"}});
  write_json(task / "task_profile.json", profile);
  const fs::path out = dir.path() / "out";
  const std::string command = std::string(AURA_HOST_EXE) + " --task " + task.string() + " --plugin-path " +
                              RUNTIME_TEST_PLUGIN_DIR + " --speed 0 --max-cycles 600 --out " + out.string() + " > " +
                              (dir.path() / "log.txt").string() + " 2>&1";
  const int status = std::system(command.c_str());
  std::ifstream log_in(dir.path() / "log.txt");
  INFO(std::string((std::istreambuf_iterator<char>(log_in)), std::istreambuf_iterator<char>()));
  REQUIRE(status == 0);
  std::optional<json> abort;
  for (const auto& d : jsonl(out / "decisions.jsonl"))
    if (!abort && d["decision"] == "ABORT" && d.value("origin", "") == "safety_guard") abort = d;
  REQUIRE(abort);
  INFO(abort->dump());
  CHECK((*abort)["rule"] == "sudden_motion");
  CHECK((*abort)["cause"]["source"] == "hazard");
  CHECK((*abort)["cause"]["cycle"] == (*abort)["cycle"]);
  const json summary = read_json(out / "summary.json");
  bool cancelled_then = false;
  for (const auto& run : summary["skills"])
    if (run["state"] == "cancelled" && run["end"].get<double>() == Approx((*abort)["t"].get<double>()))
      cancelled_then = true;
  CHECK(cancelled_then);  // a skill was running on the twin and was cancelled in that cycle
  CHECK(summary["safety"]["latency"]["cycles"]["max"] == 0);
  // The hazard held from then on: one stop, no flicker from another source.
  int guard_stops = 0;
  for (const auto& stop : summary["safety"]["stops"]) guard_stops += stop["origin"] == "safety" ? 1 : 0;
  CHECK(guard_stops == 1);
}
