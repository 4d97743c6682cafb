// Evidence accounting (#19): a monitor emitting at 10 kHz is held to its max_evidence_hz
// and the refusals are counted; evidence.jsonl stops at outputs.evidence_max_mb and says
// what it left out; evidence held back past the last cycle is counted, not lost; a string
// view with an embedded NUL is refused whole through the C ABI, never cut; summary.json
// says "final": true at the end, and is written even when the run cannot start.
#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>

#include <spdlog/sinks/ringbuffer_sink.h>
#include <spdlog/spdlog.h>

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
constexpr int kSeconds = 10;
constexpr int kFrames = kFps * kSeconds;
constexpr int kPerFrame = 334;  // 10,020 patches a second at 30 fps

const fs::path& video() {
  static aura::test::TempDir dir;
  static const fs::path file = [] {
    fs::path f = dir.path() / "clip.avi";
    cv::VideoWriter writer(f.string(), cv::CAP_FFMPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), kFps,
                           cv::Size(64, 48));
    for (int i = 0; i < kFrames; ++i) writer.write(cv::Mat(48, 64, CV_8UC3, cv::Scalar(i % 256, 40, 200)));
    return f;
  }();
  return file;
}

// The runtime test task with the flood monitor added and the sleepy one fast; `edit` may
// change the profile further.
fs::path task_copy(const aura::test::TempDir& dir, const json& flood, const std::function<void(json&)>& edit = {}) {
  const fs::path copy = dir.path() / "task";
  fs::copy(RUNTIME_TEST_TASK_DIR, copy, fs::copy_options::recursive);
  json profile;
  std::ifstream(copy / "task_profile.json") >> profile;
  for (auto& m : profile["workflow_config"]["monitors"])
    if (m["name"] == "sleepy") m["config"]["sleep_s"] = 0.0;
  profile["workflow_config"]["monitors"].push_back(flood);
  if (edit) edit(profile);
  std::ofstream(copy / "task_profile.json") << profile.dump(2);
  return copy;
}

aura::runtime::RunResult run(const fs::path& task_dir, const fs::path& out,
                             aura::runtime::ClockMode clock = aura::runtime::ClockMode::offline_blocking) {
  const aura::task::Task task = aura::task::load_task(task_dir);
  aura::plugin::Registry registry(aura::plugin::SearchPath::standard(task_dir, {RUNTIME_TEST_PLUGIN_DIR}, "", {}));
  aura::runtime::RunOptions options;
  options.source = video().string();
  options.out_dir = out;
  options.clock = clock;
  aura::runtime::Runtime runtime(task, options, registry);
  return runtime.run();
}

json read_json(const fs::path& file) {
  std::ifstream in(file);
  return json::parse(in);
}

// evidence.jsonl rows per source; every line must be whole JSON.
std::map<std::string, std::uint64_t> rows_by_source(const fs::path& file) {
  std::map<std::string, std::uint64_t> rows;
  std::ifstream in(file);
  for (std::string line; std::getline(in, line);) ++rows[json::parse(line)["source"].get<std::string>()];
  return rows;
}

std::uint64_t count(const json& object, const std::string& key) {
  return object.contains(key) ? object[key].get<std::uint64_t>() : 0;
}

}  // namespace

TEST_CASE("evidence: a 10 kHz monitor is held to its max_evidence_hz and the refusals are counted") {
  aura::test::TempDir dir;
  const json flood = {{"name", "flood"}, {"plugin", "rt_flood"}, {"max_evidence_hz", 500},
                      {"config", {{"per_frame", kPerFrame}}}};
  const auto result = run(task_copy(dir, flood), dir.path() / "out");
  REQUIRE(result.stopped_by == "source_end");
  const json summary = read_json(dir.path() / "out" / "summary.json");
  CHECK(summary["final"] == true);
  const std::uint64_t emitted = std::uint64_t{kFrames} * kPerFrame;
  const std::uint64_t refused = summary["evidence"]["rate_limited"]["flood"].get<std::uint64_t>();
  const auto rows = rows_by_source(dir.path() / "out" / "evidence.jsonl");
  const std::uint64_t accepted = rows.at("flood");
  CHECK(accepted + refused == emitted);
  // A second's worth at the start, then 500 a second of media time (offline: deterministic).
  const double media_s = double(kFrames - 1) / kFps;
  CHECK(accepted <= static_cast<std::uint64_t>(500 + 500 * media_s + 1));
  CHECK(accepted >= static_cast<std::uint64_t>(500 + 500 * media_s - 2));
  // The world model saw exactly the accepted ones; the other monitors were not limited.
  CHECK(summary["evidence_sources"]["flood"]["submitted"] == accepted);
  CHECK(count(summary["evidence"]["rate_limited"], "counter") == 0);
  CHECK(rows.at("counter") == kFrames);
  CHECK(summary["evidence"]["not_logged"].empty());
  CHECK(summary["evidence"]["log_bytes"].get<std::uint64_t>() == fs::file_size(dir.path() / "out" / "evidence.jsonl"));
  CHECK(summary["evidence"]["log_max_bytes"] == std::uint64_t{512} << 20);  // the default
}

TEST_CASE("evidence: the default rate limit is 1,000 patches a second") {
  aura::test::TempDir dir;
  const json flood = {{"name", "flood"}, {"plugin", "rt_flood"}, {"config", {{"per_frame", kPerFrame}}}};
  run(task_copy(dir, flood), dir.path() / "out");
  const json summary = read_json(dir.path() / "out" / "summary.json");
  const std::uint64_t accepted = summary["evidence_sources"]["flood"]["submitted"];
  const double media_s = double(kFrames - 1) / kFps;
  CHECK(accepted <= static_cast<std::uint64_t>(1000 + 1000 * media_s + 1));
  CHECK(accepted >= static_cast<std::uint64_t>(1000 + 1000 * media_s - 2));
  CHECK(summary["evidence"]["rate_limited"]["flood"].get<std::uint64_t>() == std::uint64_t{kFrames} * kPerFrame - accepted);
}

TEST_CASE("evidence: evidence.jsonl stops at outputs.evidence_max_mb and counts what it left out") {
  aura::test::TempDir dir;
  const json flood = {{"name", "flood"}, {"plugin", "rt_flood"}, {"max_evidence_hz", 0},  // no rate limit
                      {"config", {{"per_frame", 20}}}};
  const auto task = task_copy(dir, flood, [](json& p) { p["workflow_config"]["outputs"] = {{"evidence_max_mb", 0.25}}; });
  run(task, dir.path() / "out");
  const fs::path log = dir.path() / "out" / "evidence.jsonl";
  const std::uint64_t cap = 0.25 * 1024 * 1024;
  CHECK(fs::file_size(log) <= cap);
  CHECK(fs::file_size(log) > cap - 1000);  // it filled up to a line short of the cap
  const auto rows = rows_by_source(log);   // and every line in it is whole
  const json summary = read_json(dir.path() / "out" / "summary.json");
  const json& not_logged = summary["evidence"]["not_logged"];
  CHECK(count(not_logged, "flood") > 0);
  CHECK(count(summary["evidence"]["rate_limited"], "flood") == 0);
  // Every patch reached the world model; the log holds what fit and counts the rest.
  for (const std::string source : {"flood", "counter"}) {
    INFO(source);
    const std::uint64_t submitted = summary["evidence_sources"][source]["submitted"];
    const std::uint64_t logged = rows.count(source) ? rows.at(source) : 0;
    CHECK(logged + count(not_logged, source) == submitted);
  }
  CHECK(summary["evidence_sources"]["flood"]["submitted"] == std::uint64_t{kFrames} * 20);
  CHECK(summary["evidence"]["log_max_bytes"] == cap);
}

TEST_CASE("evidence: what a slow monitor emits after the last commit is counted (latency mode)") {
  aura::test::TempDir dir;
  const json flood = {{"name", "flood"}, {"plugin", "rt_flood"}, {"config", {{"per_frame", 0}}}};
  // sleepy declares latency_s 2: its evidence lands 2 s of media time after its call, so
  // what its calls of the last 2 s emit is still held when the video ends.
  run(task_copy(dir, flood), dir.path() / "out", aura::runtime::ClockMode::offline_latency);
  const json summary = read_json(dir.path() / "out" / "summary.json");
  const json& late = summary["evidence"]["after_last_commit"];
  CHECK(count(late, "sleepy") >= 1);
  const auto rows = rows_by_source(dir.path() / "out" / "evidence.jsonl");
  // Held evidence never reached the world model: submitted + late = what sleepy emitted
  // (its result counter: one patch per call).
  const std::uint64_t submitted = summary["evidence_sources"]["sleepy"]["submitted"];
  CHECK(submitted + count(late, "sleepy") == summary["monitors"]["sleepy"]["calls"].get<std::uint64_t>());
  CHECK(rows.at("sleepy") == submitted);
}

TEST_CASE("evidence: a string view with an embedded NUL is refused whole, not cut") {
  aura::test::TempDir dir;
  const json flood = {{"name", "flood"}, {"plugin", "rt_flood"}, {"config", {{"per_frame", 0}, {"nul", true}}}};
  auto lines = std::make_shared<spdlog::sinks::ringbuffer_sink_mt>(4096);
  spdlog::default_logger()->sinks().push_back(lines);
  run(task_copy(dir, flood), dir.path() / "out");
  spdlog::default_logger()->sinks().pop_back();
  // The plugin's log line with a NUL is logged whole, the NUL escaped.
  const auto logged = lines->last_formatted();
  CHECK(std::any_of(logged.begin(), logged.end(),
                    [](const std::string& l) { return l.find("[flood] before\\x00after") != std::string::npos; }));
  std::ifstream in(dir.path() / "out" / "snapshots.jsonl");
  json last;
  for (std::string line; std::getline(in, line);) last = json::parse(line);
  REQUIRE(last.contains("extensions"));
  CHECK(last["extensions"]["flood"]["nul_status"] == AURA_INVALID_ARGUMENT);
  CHECK_FALSE(last["extensions"]["flood"].contains("head"));  // the head before the NUL was not taken
  const auto rows = rows_by_source(dir.path() / "out" / "evidence.jsonl");
  CHECK(rows.at("flood") == 1);  // the status report only
  const json summary = read_json(dir.path() / "out" / "summary.json");
  CHECK(summary["evidence"]["invalid"]["flood"] == 1);
}

TEST_CASE("records: a run whose plugins cannot all be loaded still writes summary.json with why") {
  aura::test::TempDir dir;
  const json missing = {{"name", "ghost"}, {"plugin", "no_such_plugin"}};
  const fs::path out = dir.path() / "out";
  CHECK_THROWS_WITH(run(task_copy(dir, missing), out), Catch::Contains("could not all be loaded"));
  const json summary = read_json(out / "summary.json");
  CHECK(summary["final"] == true);
  CHECK(summary["started"] == false);
  CHECK(summary["stopped_by"] == "error");
  CHECK(summary["cycles"] == 0);
  CHECK(summary["error"].get<std::string>().find("plugin \"no_such_plugin\" not found") != std::string::npos);
  CHECK(fs::exists(out / "decisions.jsonl"));
}
