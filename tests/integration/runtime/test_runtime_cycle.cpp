// The sense-decide-act cycle over a generated 30 s video with test plugins of every kind:
// every frame reaches a fast monitor, a 2 s-per-call monitor never stalls a live run, a
// failing monitor is isolated, latency mode lands slow evidence late, and two offline
// runs write identical files.
#include <catch2/catch.hpp>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <functional>
#include <thread>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "aura/plugin/registry.hpp"
#include "aura/runtime/runtime.hpp"
#include "aura/task/loader.hpp"
#include "temp_dir.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr int kFps = 30;
constexpr int kSeconds = 30;

const fs::path& video() {
  static aura::test::TempDir dir;
  static const fs::path file = [] {
    fs::path f = dir.path() / "clip.avi";
    cv::VideoWriter writer(f.string(), cv::CAP_FFMPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), kFps,
                           cv::Size(64, 48));
    for (int i = 0; i < kFps * kSeconds; ++i) {
      cv::Mat frame(48, 64, CV_8UC3, cv::Scalar(i % 256, 40, 200));
      cv::circle(frame, {i % 64, 24}, 5, cv::Scalar(255, 255, 255), -1);
      writer.write(frame);
    }
    return f;
  }();
  return file;
}

// A copy of the test task whose profile `edit` may change.
fs::path task_copy(const aura::test::TempDir& dir, const std::function<void(json&)>& edit) {
  const fs::path copy = dir.path() / "task";
  fs::copy(RUNTIME_TEST_TASK_DIR, copy, fs::copy_options::recursive);
  json profile;
  std::ifstream(copy / "task_profile.json") >> profile;
  edit(profile);
  std::ofstream(copy / "task_profile.json") << profile.dump(2);
  return copy;
}

void set_monitor(json& profile, const std::string& name, const json& fields) {
  for (auto& m : profile["workflow_config"]["monitors"])
    if (m["name"] == name) m.update(fields);
}

aura::runtime::RunResult run(const fs::path& task_dir, aura::runtime::RunOptions options) {
  const aura::task::Task task = aura::task::load_task(task_dir);
  aura::plugin::Registry registry(aura::plugin::SearchPath::standard(task_dir, {RUNTIME_TEST_PLUGIN_DIR}, "", {}));
  aura::runtime::Runtime runtime(task, options, registry);
  return runtime.run();
}

std::string slurp(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<json> jsonl(const fs::path& file) {
  std::vector<json> rows;
  std::ifstream in(file);
  for (std::string line; std::getline(in, line);) rows.push_back(json::parse(line));
  return rows;
}

}  // namespace

TEST_CASE("offline blocking: every frame reaches the fast monitor and the skill runs once") {
  aura::test::TempDir dir;
  const fs::path task = task_copy(dir, [](json& p) { set_monitor(p, "sleepy", {{"config", {{"sleep_s", 0.0}}}}); });
  aura::runtime::RunOptions options;
  options.source = video().string();
  options.out_dir = dir.path() / "out";
  const auto result = run(task, options);

  CHECK(result.stopped_by == "source_end");
  CHECK(result.cycles == kFps * kSeconds);
  const json summary = json::parse(slurp(dir.path() / "out" / "summary.json"));
  CHECK(summary["monitors"]["counter"]["calls"] == kFps * kSeconds);
  CHECK(summary["monitors"]["sleepy"]["calls"] == kFps * kSeconds);  // blocking: awaited every frame
  CHECK(summary["decisions"]["by_type"]["EXECUTE_ACTION"] == 1);

  const json track = json::parse(slurp(dir.path() / "out" / "predicted_track.json"));
  REQUIRE(track["events"].size() == 1);
  CHECK(track["events"][0]["skill"] == "wave");
  // frame 60 (t = 59/30 s) completes "observe"; the decision follows in that cycle.
  CHECK(track["events"][0]["start"].get<double>() == Approx(59.0 / kFps));
  CHECK(track["events"][0]["end"].get<double>() - track["events"][0]["start"].get<double>() ==
        Approx(3.0).margin(1.0 / kFps));
  CHECK(track["duration"].get<double>() == Approx(kSeconds));

  const auto snapshots = jsonl(dir.path() / "out" / "snapshots.jsonl");
  REQUIRE(!snapshots.empty());
  CHECK(snapshots.back()["state"]["frames_seen"] == kFps * kSeconds);
  CHECK(snapshots.back()["state"]["waved"] == true);
}

TEST_CASE("a malformed engine answer becomes WAIT naming the field; it never reaches the robot") {
  const auto malformed = [](const std::string& answer, const std::string& problem) {
    aura::test::TempDir dir;
    const fs::path task = task_copy(dir, [&](json& p) {
      set_monitor(p, "sleepy", {{"enabled", false}});
      p["workflow_config"]["decision_engine"]["config"] = {{"answer", answer}};
    });
    aura::runtime::RunOptions options;
    options.source = video().string();
    options.out_dir = dir.path() / "out";
    options.max_cycles = 90;  // frame 60 completes "observe"
    run(task, options);
    const auto decisions = jsonl(dir.path() / "out" / "decisions.jsonl");
    const auto refused = std::find_if(decisions.begin(), decisions.end(),
                                      [](const json& row) { return row["confidence"] == 0.0; });
    REQUIRE(refused != decisions.end());
    CHECK((*refused)["decision"] == "WAIT");
    CHECK((*refused)["action"].is_null());
    CHECK((*refused)["trace"] == json::array({"runtime: the decision is malformed: " + problem}));
    const json track = json::parse(slurp(dir.path() / "out" / "predicted_track.json"));
    CHECK(track["events"].empty());
    const json summary = json::parse(slurp(dir.path() / "out" / "summary.json"));
    CHECK_FALSE(summary["decisions"]["by_type"].contains("EXECUTE_ACTION"));
  };
  malformed(R"({"type": "EXECUTE_ACTION", "action": null})",
            "/action: found null or nothing with EXECUTE_ACTION, expected the skill id to run");
  malformed(R"({"type": "EXECUTE_ACTION", "action": "wave", "confidence": 2})",
            "/confidence: found 2, expected a number in [0, 1]");
  malformed(R"({"type": "EXECUTE_ACTION", "action": "wave", "parameters": [1]})",
            "/parameters: found an array, expected an object or null");
}

TEST_CASE("the event types an episode marks monitor-only never reach the world model's events") {
  aura::test::TempDir dir;
  const fs::path task = task_copy(dir, [](json& p) { set_monitor(p, "sleepy", {{"enabled", false}}); });
  const fs::path episode = dir.path() / "episode";
  fs::create_directories(episode);
  fs::copy_file(video(), episode / "workspace.avi");
  std::ofstream(episode / "events.jsonl")
      << R"({"t": 0.5, "type": "step_state", "steps": {"observe": "completed"}, "state": {}})" "\n"
      << R"({"t": 0.5, "type": "utterance", "text": "hello"})" "\n";
  aura::runtime::RunOptions options;
  options.source = episode.string();
  options.out_dir = dir.path() / "out";
  options.max_cycles = 30;
  run(task, options);
  std::vector<std::string> types;
  for (const json& row : jsonl(dir.path() / "out" / "evidence.jsonl"))
    if (row["source"] == "events")
      for (const json& event : row["patch"]["events"]) types.push_back(event["type"]);
  CHECK(types == std::vector<std::string>{"utterance"});
}

TEST_CASE("two offline runs write identical files") {
  aura::test::TempDir dir;
  const fs::path task = task_copy(dir, [](json& p) { set_monitor(p, "sleepy", {{"config", {{"sleep_s", 0.0}}}}); });
  for (const char* out : {"a", "b"}) {
    aura::runtime::RunOptions options;
    options.source = video().string();
    options.out_dir = dir.path() / out;
    options.worker_threads = 3;
    run(task, options);
  }
  for (const char* file : {"decisions.jsonl", "evidence.jsonl", "snapshots.jsonl", "predicted_track.json"}) {
    INFO(file);
    const std::string a = slurp(dir.path() / "a" / file);
    CHECK(!a.empty());
    CHECK(a == slurp(dir.path() / "b" / file));
  }
  json sa = json::parse(slurp(dir.path() / "a" / "summary.json"));
  json sb = json::parse(slurp(dir.path() / "b" / "summary.json"));
  sa.erase("timing");
  sb.erase("timing");
  CHECK(sa == sb);
}

TEST_CASE("live: a monitor that sleeps 2 s per call never blocks the cycle") {
  aura::test::TempDir dir;
  const fs::path task = task_copy(dir, [](json&) {});  // sleepy sleeps 2 s per call
  aura::runtime::RunOptions options;
  options.source = video().string();
  options.clock = aura::runtime::ClockMode::live;
  options.out_dir = dir.path() / "out";
  const auto start = std::chrono::steady_clock::now();
  const auto result = run(task, options);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  const json summary = json::parse(slurp(dir.path() / "out" / "summary.json"));
  const auto counter_calls = summary["monitors"]["counter"]["calls"].get<int>();
  const auto sleepy_calls = summary["monitors"]["sleepy"]["calls"].get<int>();
  INFO("wall " << wall << " s, cycles " << result.cycles << ", counter " << counter_calls << ", sleepy "
               << sleepy_calls);
  // The loop kept the video's rate: (nearly) every frame was a cycle and reached the fast
  // monitor, while the slow one ran about once per 2 s on the newest frame.
  CHECK(result.cycles >= static_cast<std::uint64_t>(kFps * kSeconds * 95 / 100));
  CHECK(counter_calls == static_cast<int>(result.cycles));
  CHECK(sleepy_calls >= kSeconds / 2 - 2);
  CHECK(sleepy_calls <= kSeconds / 2 + 1);
  CHECK(summary["monitors"]["sleepy"]["dropped_busy"].get<int>() > kFps * kSeconds / 2);
}

TEST_CASE("a failing monitor is isolated, reported, and fatal only when the profile says so") {
  aura::test::TempDir dir;
  const fs::path task = task_copy(dir, [](json& p) {
    set_monitor(p, "sleepy", {{"config", {{"sleep_s", 0.0}}}});
    set_monitor(p, "failing", {{"enabled", true}});
  });
  aura::runtime::RunOptions options;
  options.source = video().string();
  options.out_dir = dir.path() / "out";
  options.max_consecutive_failures = 3;
  const auto result = run(task, options);
  CHECK(result.stopped_by == "source_end");
  const json summary = json::parse(slurp(dir.path() / "out" / "summary.json"));
  CHECK(summary["monitors"]["failing"]["degraded"] == true);
  CHECK(summary["monitors"]["failing"]["failures"] == 3);
  CHECK(summary["monitors"]["failing"]["last_error"].get<std::string>().find("camera cable unplugged") !=
        std::string::npos);
  CHECK(summary["degraded_monitors"] == json::array({"failing"}));
  CHECK(summary["monitors"]["counter"]["calls"] == kFps * kSeconds);

  aura::test::TempDir dir2;
  const fs::path fatal = task_copy(dir2, [](json& p) {
    set_monitor(p, "sleepy", {{"config", {{"sleep_s", 0.0}}}});
    set_monitor(p, "failing", {{"enabled", true}, {"fatal_when_degraded", true}});
  });
  options.out_dir = dir2.path() / "out";
  const auto stopped = run(fatal, options);
  CHECK(stopped.stopped_by == "error");
  CHECK(stopped.error.find("monitor 'failing' is degraded") != std::string::npos);
  CHECK(stopped.cycles == 3);
  CHECK(stopped.exit_code() == 1);
}

TEST_CASE("offline latency: a slow monitor's evidence lands at t + latency") {
  aura::test::TempDir dir;
  const fs::path task = task_copy(dir, [](json& p) { set_monitor(p, "sleepy", {{"config", {{"sleep_s", 0.0}}}}); });
  aura::runtime::RunOptions options;
  options.source = video().string();
  options.clock = aura::runtime::ClockMode::offline_latency;
  options.out_dir = dir.path() / "out";
  run(task, options);
  std::vector<double> landed;
  for (const auto& row : jsonl(dir.path() / "out" / "evidence.jsonl"))
    if (row["source"] == "sleepy") landed.push_back(row["t"]);
  // Called at t = 0, 2, 4, ... (busy for its 2 s latency in between); each result lands 2 s later.
  REQUIRE(landed.size() >= 13);
  for (std::size_t i = 0; i < landed.size(); ++i) CHECK(landed[i] == Approx(2.0 * static_cast<double>(i + 1)).margin(0.05));
}

TEST_CASE("commands from another thread reach the cycle: trigger, busy, stop, disable, utterance") {
  aura::test::TempDir dir;
  const fs::path task_dir = task_copy(dir, [](json& p) { set_monitor(p, "sleepy", {{"enabled", false}}); });
  const aura::task::Task task = aura::task::load_task(task_dir);
  aura::plugin::Registry registry(aura::plugin::SearchPath::standard(task_dir, {RUNTIME_TEST_PLUGIN_DIR}, "", {}));
  aura::runtime::RunOptions options;
  options.source = "pattern:64x48@30:4";
  options.clock = aura::runtime::ClockMode::live;
  options.out_dir = dir.path() / "out";
  aura::runtime::Runtime runtime(task, options, registry);
  std::thread cycle([&] { runtime.run(); });

  using aura::runtime::CommandResult;
  auto& control = runtime.control();
  const CommandResult unknown = control.submit(aura::runtime::ExecuteSkill{"juggle", json::object()}).get();
  CHECK_FALSE(unknown.ok);
  CHECK(unknown.code == "unknown_skill");
  // Forced: wave waits for the step "observe" (the engine's gates), which this test does not.
  const CommandResult started =
      control.submit(aura::runtime::ExecuteSkill{"wave", {{"hand", "left"}}, true, "runtime test: at once"}).get();
  CHECK(started.ok);
  CHECK(started.message == "started 'wave' (forced)");
  const CommandResult busy = control.submit(aura::runtime::ExecuteSkill{"wave", json::object()}).get();
  CHECK(busy.code == "robot_busy");
  const CommandResult stopped = control.submit(aura::runtime::StopRobot{}).get();
  CHECK(stopped.message == "stopped 'wave'");
  CHECK(control.submit(aura::runtime::Utterance{"bring the cup", "operator"}).get().ok);
  CHECK(control.submit(aura::runtime::SetMonitorEnabled{"nobody", false}).get().code == "unknown_monitor");
  CHECK(control.submit(aura::runtime::SetMonitorEnabled{"counter", false}).get().ok);
  const auto calls_when_disabled = (*control.status())["monitors"]["counter"]["calls"].get<int>();
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  CHECK((*control.status())["monitors"]["counter"]["calls"].get<int>() <= calls_when_disabled + 1);
  cycle.join();

  bool heard = false;
  for (const auto& row : jsonl(dir.path() / "out" / "evidence.jsonl")) {
    if (row["source"] == "events" && row["patch"]["events"][0]["text"] == "bring the cup") heard = true;
  }
  CHECK(heard);
  const auto decisions = jsonl(dir.path() / "out" / "decisions.jsonl");
  const bool manual = std::any_of(decisions.begin(), decisions.end(), [](const json& d) {
    return d.value("origin", "") == "operator" && d["action"] == "wave";
  });
  CHECK(manual);
  const json summary = json::parse(slurp(dir.path() / "out" / "summary.json"));
  CHECK(summary["skills"][0]["state"] == "cancelled");

  // The world's record of the run, per skill and per argument set (what engines gate on).
  const auto snapshots = jsonl(dir.path() / "out" / "snapshots.jsonl");
  REQUIRE_FALSE(snapshots.empty());
  const json wave = snapshots.back()["extensions"]["skills"]["wave"];
  INFO(wave.dump());
  CHECK(wave["status"] == "cancelled");
  CHECK(wave["runs"] == 1);
  CHECK(wave["failures"] == 1);
  REQUIRE(wave["instances"].size() == 1);
  const json& instance = wave["instances"][0];
  CHECK(instance["parameters"] == json{{"hand", "left"}});
  CHECK(instance["status"] == "cancelled");
  CHECK(instance["runs"] == 1);
  CHECK(instance["failures"] == 1);
  CHECK(instance["last_end"].get<double>() >= instance["last_start"].get<double>());
}
