// The replay monitor end to end: aura-host runs tasks/hand_layup offline on an episode the
// test generates (a video plus annotations.json), the replay monitor writes intent.jsonl,
// and aura-eval intent scores it against the same annotations.
#include <catch2/catch.hpp>

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "temp_dir.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const fs::path kTask = fs::path(AURA_SOURCE_DIR) / "tasks" / "hand_layup";

struct Run {
  int status = -1;
  std::string out, err;
};

std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

Run run(const std::string& exe, const std::string& arguments, const fs::path& dir) {
  const fs::path out = dir / "stdout.txt", err = dir / "stderr.txt";
  const std::string command = "'" + exe + "' " + arguments + " >'" + out.string() + "' 2>'" + err.string() + "'";
  const int raw = std::system(command.c_str());
  return Run{WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, slurp(out), slurp(err)};
}

// 10 s at 10 fps, and the annotations of a short resin preparation with a gap (7.0-7.3).
const json& annotations() {
  static const json a = json::parse(R"({
    "duration": 10.0,
    "interventions": [{"skill": "move_resin_to_workplace", "start": 1.0, "end": 3.0}],
    "steps": [{"step": "place_cup_on_scale", "start": 0.0, "end": 2.0},
              {"step": "add_resin", "start": 2.0, "end": 4.0},
              {"step": "add_hardener", "start": 4.0, "end": 5.5},
              {"step": "weigh_mixture", "start": 5.5, "end": 7.0},
              {"step": "mix_resin", "start": 7.3, "end": 9.0}],
    "state_keyframes": [{"t": 0.0, "state": {"resin_added": false, "hardener_added": false, "layers_placed": 0}},
                        {"t": 3.0, "state": {"resin_added": true}},
                        {"t": 5.0, "state": {"hardener_added": true}},
                        {"t": 8.5, "state": {"mixture_mixed": true, "current_phase": "layup"}}]})");
  return a;
}

fs::path make_episode(const fs::path& dir) {
  const fs::path ep = dir / "ep01";
  fs::create_directories(ep);
  cv::VideoWriter writer((ep / "workspace.avi").string(), cv::CAP_FFMPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'),
                         10, cv::Size(64, 48));
  REQUIRE(writer.isOpened());
  for (int i = 0; i < 100; ++i) {
    cv::Mat frame(48, 64, CV_8UC3, cv::Scalar(30, 30, 30 + i));
    cv::circle(frame, {i % 64, 24}, 4, cv::Scalar(255, 255, 255), -1);
    writer.write(frame);
  }
  writer.release();
  std::ofstream(ep / "annotations.json") << annotations().dump(2);
  return ep;
}

std::string host_args(const fs::path& ep, const fs::path& out, const std::string& extra = "") {
  return "--task '" + kTask.string() + "' --source '" + ep.string() + "' --offline blocking --mode bt-only --out '" +
         out.string() +
         "' --set workflow_config.monitors.replay.enabled=true "
         "--set workflow_config.monitors.perception.enabled=false " +
         extra;
}

std::vector<json> lines(const fs::path& file) {
  std::vector<json> out;
  std::ifstream in(file);
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) out.push_back(json::parse(line));
  return out;
}

}  // namespace

TEST_CASE("replay on hand_layup: intent.jsonl scores 1.0 against its own annotations") {
  aura::test::TempDir dir;
  const fs::path ep = make_episode(dir.path());
  const fs::path out = dir.path() / "run";
  const Run host = run(AURA_HOST_EXE, host_args(ep, out), dir.path());
  INFO(host.out << host.err);
  REQUIRE(host.status == 0);

  const auto records = lines(out / "intent.jsonl");
  // One record per change point: 0, 2, 3, 4, 5, 5.5, 7, 7.3, 8.5, 9.
  REQUIRE(records.size() == 10);
  CHECK(records[0]["t"] == 0.0);
  CHECK(records[0]["current_action"] == "place_cup_on_scale");
  CHECK(records[0]["next_action"] == "add_resin");
  CHECK(records[6]["t"] == 7.0);
  CHECK(records[6]["current_action"] == "idle");  // the gap before mix_resin
  CHECK(records[6]["next_action"] == "mix_resin");
  CHECK(records[9]["steps"]["mix_resin"] == "completed");
  CHECK(records[9]["state"]["mixture_mixed"] == true);

  // The same beliefs reached the world model as the replay's evidence.
  std::size_t replay_evidence = 0;
  for (const auto& e : lines(out / "evidence.jsonl"))
    if (e["source"] == "replay") ++replay_evidence;
  CHECK(replay_evidence == 10);
  const auto snapshots = lines(out / "snapshots.jsonl");
  REQUIRE_FALSE(snapshots.empty());
  CHECK(snapshots.back()["steps"]["mix_resin"] == "completed");
  CHECK(snapshots.back()["state"]["current_phase"] == "layup");

  const Run eval = run(AURA_EVAL_EXE,
                       "intent --gt '" + (ep / "annotations.json").string() + "' --pred '" +
                           (out / "intent.jsonl").string() + "' --json",
                       dir.path());
  INFO(eval.err);
  REQUIRE(eval.status == 0);
  const json m = json::parse(eval.out);
  CHECK(m["records"] == 10);
  CHECK(m["combined_f1"] == 1.0);
  CHECK(m["step_status_accuracy"] == 1.0);
  CHECK(m["current_action_accuracy"] == 1.0);
  CHECK(m["next_action_accuracy"] == 1.0);
  CHECK(m["state_accuracy"] == 1.0);
}

TEST_CASE("replay on hand_layup: a delay and seeded noise are reproducible and cost intent accuracy") {
  aura::test::TempDir dir;
  const fs::path ep = make_episode(dir.path());
  const std::string noise =
      "--set 'workflow_config.monitors.replay.config={\"delay_s\": 0.5, \"noise\": "
      "{\"seed\": 7, \"drop\": 0.2, \"flip\": 0.3, \"jitter_s\": 0.2}}'";
  const Run a = run(AURA_HOST_EXE, host_args(ep, dir.path() / "a", noise), dir.path());
  INFO(a.out << a.err);
  REQUIRE(a.status == 0);
  const Run b = run(AURA_HOST_EXE, host_args(ep, dir.path() / "b", noise), dir.path());
  REQUIRE(b.status == 0);
  const std::string log_a = slurp(dir.path() / "a" / "intent.jsonl");
  CHECK(log_a == slurp(dir.path() / "b" / "intent.jsonl"));
  CHECK(slurp(dir.path() / "a" / "evidence.jsonl") == slurp(dir.path() / "b" / "evidence.jsonl"));

  const auto records = lines(dir.path() / "a" / "intent.jsonl");
  REQUIRE_FALSE(records.empty());
  CHECK(records.size() < 10);  // seed 7 drops some of the ten beliefs
  bool flipped = false;
  for (const auto& r : records) {
    CHECK(r["t"].get<double>() >= r["source_t"].get<double>() + 0.3 - 1e-9);  // delay 0.5 - jitter 0.2
    flipped = flipped || r.contains("flipped");
  }
  CHECK(flipped);

  const Run eval = run(AURA_EVAL_EXE,
                       "intent --gt '" + (ep / "annotations.json").string() + "' --pred '" +
                           (dir.path() / "a" / "intent.jsonl").string() + "' --json",
                       dir.path());
  REQUIRE(eval.status == 0);
  CHECK(json::parse(eval.out)["combined_f1"].get<double>() < 1.0);
}

TEST_CASE("replay: --check passes without a source; a source without annotations is a clear error") {
  aura::test::TempDir dir;
  const Run check =
      run(AURA_HOST_EXE, "--task '" + kTask.string() + "' --check --set workflow_config.monitors.replay.enabled=true",
          dir.path());
  INFO(check.out << check.err);
  CHECK(check.status == 0);
  CHECK(check.out.find("replay") != std::string::npos);

  const Run pattern = run(AURA_HOST_EXE,
                          "--task '" + kTask.string() +
                              "' --source pattern:32x24@10:1 --mode bt-only "
                              "--set workflow_config.monitors.replay.enabled=true "
                              "--set workflow_config.monitors.perception.enabled=false",
                          dir.path());
  CHECK(pattern.status != 0);
  CHECK(pattern.err.find("replay: config.annotations is \"source\", but the run's source pattern has no "
                         "annotations.json; run on an episode folder that has one") != std::string::npos);

  const Run missing = run(AURA_HOST_EXE,
                          "--task '" + kTask.string() +
                              "' --check --set workflow_config.monitors.replay.enabled=true "
                              "--set workflow_config.monitors.replay.config.annotations=episodes/none/annotations.json",
                          dir.path());
  CHECK(missing.status != 0);
  CHECK(missing.err.find("episodes/none/annotations.json") != std::string::npos);
}

namespace {

// A copy of hand_layup with the wrist IMU's variable operator_sudden_motion and the safety
// rule on it, an "imu" monitor reporting a burst in [1.95, 4.05) s and a second IMU instance,
// "imu_shadow", that keeps reporting false. `owned`: the variable is owned by imu.
fs::path imu_task(const fs::path& dir, bool owned) {
  const fs::path task = dir / "hand_layup_imu";
  fs::copy(kTask, task, fs::copy_options::recursive);
  json schema = json::parse(slurp(task / "state_schema.json"));
  schema["variables"]["operator_sudden_motion"] = {
      {"type", "boolean"}, {"default", false}, {"description", "The wrist IMU sees a sudden motion."}};
  if (owned) schema["variables"]["operator_sudden_motion"]["owners"] = {"imu"};
  std::ofstream(task / "state_schema.json") << schema.dump(2);
  json profile = json::parse(slurp(task / "task_profile.json"));
  auto& monitors = profile["workflow_config"]["monitors"];
  monitors.push_back({{"name", "imu"},
                      {"plugin", "test_imu"},
                      {"writes", {"operator_sudden_motion"}},
                      {"config", {{"variable", "operator_sudden_motion"}, {"bursts", {{1.95, 4.05}}}}}});
  if (owned)
    monitors.push_back({{"name", "imu_shadow"},
                        {"plugin", "test_imu"},
                        {"priority", 90},
                        {"config", {{"variable", "operator_sudden_motion"}}}});
  profile["safety_rules"].push_back({{"id", "sudden_motion"},
                                     {"condition", "operator_sudden_motion == true"},
                                     {"decision", "ABORT"},
                                     {"message", "The operator moved suddenly."}});
  std::ofstream(task / "task_profile.json") << profile.dump(2);
  return task;
}

}  // namespace

TEST_CASE("replay next to a wrist IMU that owns its flag: replay leaves it alone, a non-owner is refused") {
  aura::test::TempDir dir;
  const fs::path ep = make_episode(dir.path());
  json truth = annotations();  // the ground truth says no sudden motion, as the twin's step_state would
  truth["state_keyframes"][0]["state"]["operator_sudden_motion"] = false;
  std::ofstream(ep / "annotations.json") << truth.dump(2);
  const fs::path task = imu_task(dir.path(), true);
  const fs::path out = dir.path() / "run";
  const Run host = run(AURA_HOST_EXE,
                       "--task '" + task.string() + "' --source '" + ep.string() +
                           "' --offline blocking --mode bt-only --out '" + out.string() + "' --plugin-path '" +
                           REPLAY_TEST_PLUGIN_DIR +
                           "' --set workflow_config.monitors.replay.enabled=true "
                           "--set workflow_config.monitors.perception.enabled=false",
                       dir.path());
  INFO(host.out << host.err);
  REQUIRE(host.status == 0);

  // The replay believes the ground truth (intent.jsonl) but does not write the IMU's flag.
  const auto records = lines(out / "intent.jsonl");
  REQUIRE_FALSE(records.empty());
  CHECK(records[0]["state"]["operator_sudden_motion"] == false);
  std::size_t replay = 0, shadow_refusals = 0;
  for (const auto& e : lines(out / "evidence.jsonl")) {
    if (e["source"] == "replay") {
      ++replay;
      CHECK_FALSE(e["patch"]["state"].contains("operator_sudden_motion"));
      CHECK_FALSE(e.contains("refused"));
    } else if (e["source"] == "imu") {
      CHECK_FALSE(e.contains("refused"));
    } else if (e["source"] == "imu_shadow") {
      // Every one of the shadow's writes is refused, with the field, its owners and why.
      REQUIRE(e.contains("refused"));
      REQUIRE(e["refused"].size() == 1);
      CHECK(e["refused"][0] == json{{"pointer", "/state/operator_sudden_motion"},
                                    {"reason", "not_owner"},
                                    {"message", "operator_sudden_motion is owned by imu; \"imu_shadow\" is not an owner"},
                                    {"field", "operator_sudden_motion"},
                                    {"owners", {"imu"}}});
      CHECK_FALSE(e.contains("rejected"));
      ++shadow_refusals;
    }
  }
  CHECK(replay == 10);
  CHECK(shadow_refusals > 50);  // about one per frame

  // The flag held through the burst although replay and the higher-priority shadow said false.
  for (const auto& s : lines(out / "snapshots.jsonl")) {
    const double t = s["t"].get<double>();
    INFO("snapshot at t = " << t);
    CHECK(s["state"]["operator_sudden_motion"] == (t >= 1.95 && t < 4.05));
  }
  bool aborted_in_burst = false;
  for (const auto& d : lines(out / "decisions.jsonl")) {
    const double t = d["t"].get<double>();
    aborted_in_burst = aborted_in_burst || (d["decision"] == "ABORT" && t >= 1.95 && t < 4.05);
  }
  CHECK(aborted_in_burst);

  const json summary = json::parse(slurp(out / "summary.json"));
  const json& shadow = summary["evidence_sources"]["imu_shadow"];
  CHECK(shadow["partially_applied"] == shadow_refusals);
  CHECK(shadow["applied"] == 0);
  CHECK(shadow["last_rejection"] ==
        "/state/operator_sudden_motion: not_owner: operator_sudden_motion is owned by imu; \"imu_shadow\" is not an owner");
  CHECK(summary["evidence_sources"]["imu"]["applied"] == shadow_refusals);
  CHECK(summary["evidence_sources"]["imu"]["partially_applied"] == 0);
}

TEST_CASE("--check warns, and passes, when two monitors write a field that nobody owns") {
  aura::test::TempDir dir;
  const fs::path task = imu_task(dir.path(), false);
  const Run check = run(AURA_HOST_EXE,
                        "--task '" + task.string() + "' --check --plugin-path '" + REPLAY_TEST_PLUGIN_DIR +
                            "' --set workflow_config.monitors.replay.enabled=true",
                        dir.path());
  INFO(check.out << check.err);
  CHECK(check.status == 0);
  CHECK(check.out.find("check passed") != std::string::npos);
  CHECK(check.err.find("warning: " + (task / "task_profile.json").string() +
                       ": /workflow_config/monitors/9/writes: the monitors replay, imu all write "
                       "\"operator_sudden_motion\" and none owns it") != std::string::npos);

  // Owned by the IMU: no warning.
  aura::test::TempDir owned_dir;
  const fs::path owned = imu_task(owned_dir.path(), true);
  const Run quiet = run(AURA_HOST_EXE,
                        "--task '" + owned.string() + "' --check --plugin-path '" + REPLAY_TEST_PLUGIN_DIR +
                            "' --set workflow_config.monitors.replay.enabled=true",
                        owned_dir.path());
  INFO(quiet.out << quiet.err);
  CHECK(quiet.status == 0);
  CHECK(quiet.err.find("warning:") == std::string::npos);

  // An owner that is no monitor is an error naming the file and pointer.
  json schema = json::parse(slurp(owned / "state_schema.json"));
  schema["variables"]["operator_sudden_motion"]["owners"] = {"wrist"};
  std::ofstream(owned / "state_schema.json") << schema.dump(2);
  const Run wrong = run(AURA_HOST_EXE, "--task '" + owned.string() + "' --check", owned_dir.path());
  CHECK(wrong.status != 0);
  CHECK(wrong.err.find("state_schema.json: /variables/operator_sudden_motion/owners/0: found \"wrist\", expected the "
                       "name of an enabled monitor") != std::string::npos);
}
