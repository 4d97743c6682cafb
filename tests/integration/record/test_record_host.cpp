// aura-host --record DIR, each run a real aura-host process:
//  - a twin run recorded, then replayed through `aura-host --source DIR` (the replay monitor
//    on the recorded step states) and scored with `aura-eval score` against the recording's
//    own annotations.json: the replay makes the same interventions (A-Score 1);
//  - SIGINT mid-recording: exit 130, and the folder is an episode --source and aura-eval
//    both read (the MP4 decodes to as many frames as signals.h5 has timestamps);
//  - SIGKILL mid-recording: no MP4, but the workspace.mkv being written decodes to within a
//    second of the frame times signals.h5 had flushed, and --source DIR replays it;
//  - an unwritable folder, and a full disk (a 1 MiB tmpfs, when this process may mount one):
//    a clear error, and the run goes on to its end.
#include <catch2/catch.hpp>

#include <fcntl.h>
#include <signal.h>
#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/videoio.hpp>

#include "child_process.hpp"
#include "h5_read.hpp"
#include "temp_dir.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const std::string kTask = std::string(AURA_SOURCE_DIR) + "/tasks/hand_layup";

using Process = aura::test::ChildProcess;
using aura::test::slurp;
using aura::test::wait_exit;

Process start(const std::string& exe, const std::vector<std::string>& args, const fs::path& log_stem) {
  return aura::test::start_process(exe, args, log_stem);
}

json read_json(const fs::path& file) { return json::parse(slurp(file)); }

int decoded_frames(const fs::path& file) {
  cv::VideoCapture capture(file.string(), cv::CAP_FFMPEG);
  if (!capture.isOpened()) return -1;
  int n = 0;
  cv::Mat frame;
  while (capture.read(frame) && !frame.empty()) ++n;
  return n;
}

// The replay of an episode: the replay monitor on its recorded step states.
std::vector<std::string> replay_args(const fs::path& episode, const fs::path& out) {
  return {"--task", kTask, "--source", episode.string(), "--set", "workflow_config.monitors.replay.enabled=true",
          "--set", "workflow_config.monitors.replay.config.from=events", "--offline", "blocking", "--out", out.string()};
}

double ascore(const std::string& text) {
  std::smatch m;
  REQUIRE(std::regex_search(text, m, std::regex("A-Score ([0-9.]+)")));
  return std::stod(m[1]);
}

// The MP4 decodes to as many frames as signals.h5 times, and the times rise.
void check_video(const fs::path& episode) {
  const auto times = aura::test::read_h5(episode / "signals.h5", "/video/workspace/t").values;
  REQUIRE(!times.empty());
  CHECK(decoded_frames(episode / "workspace.mp4") == static_cast<int>(times.size()));
  for (std::size_t i = 1; i < times.size(); ++i) REQUIRE(times[i] > times[i - 1]);
  const json summary = read_json(episode / "summary.json");
  CHECK(summary["final"] == true);
  CHECK(summary["streams"]["workspace"]["frames_written"] == times.size());
}

}  // namespace

TEST_CASE("a recorded twin run replays through --source DIR and scores against its own interventions") {
  aura::test::TempDir tmp;
  const fs::path rec = tmp.path() / "rec";
  // Intent from the twin's step states (--intent oracle), as the replay below takes it from
  // the recorded ones: the replayed run then makes the recorded run's interventions.
  const Process run = start(AURA_HOST_EXE, {"--task", kTask, "--speed", "0", "--intent", "oracle", "--record",
                                            rec.string(), "--out", (tmp.path() / "run").string()},
                            tmp.path() / "run");
  REQUIRE(wait_exit(run, 400) == 0);
  INFO(slurp(run.err));
  CHECK(slurp(run.out).find("recording: " + rec.string()) != std::string::npos);
  check_video(rec);
  const json summary = read_json(rec / "summary.json");
  CHECK(summary["frames_dropped"] == 0);
  CHECK(summary["error"].is_null());
  const auto q = aura::test::read_h5(rec / "signals.h5", "/robot/joint_positions");
  REQUIRE(q.dims.size() == 2);
  CHECK(q.dims[0] == summary["robot_samples"].get<unsigned long long>());
  double moved = 0.0;
  for (std::size_t i = 0; i < q.values.size(); i += 6) moved = std::max(moved, std::abs(q.values[i] - q.values[0]));
  CHECK(moved > 0.1);  // the arm went somewhere
  const json annotations = read_json(rec / "annotations.json");
  CHECK(annotations["interventions"].size() == 4);

  const Process replay = start(AURA_HOST_EXE, replay_args(rec, tmp.path() / "replay"), tmp.path() / "replay");
  REQUIRE(wait_exit(replay, 400) == 0);
  CHECK(slurp(replay.out).find("A-Score vs the episode's interventions") != std::string::npos);
  const Process eval = start(AURA_EVAL_EXE, {"score", "--gt", (rec / "annotations.json").string(), "--pred",
                                             (tmp.path() / "replay" / "predicted_track.json").string()}, tmp.path() / "eval");
  REQUIRE(wait_exit(eval, 60) == 0);
  CHECK(ascore(slurp(eval.out)) == Approx(1.0).margin(1e-3));
}

TEST_CASE("SIGINT mid-recording leaves an episode --source and aura-eval both read") {
  aura::test::TempDir tmp;
  const fs::path rec = tmp.path() / "rec";
  const Process run = start(AURA_HOST_EXE, {"--task", kTask, "--speed", "4", "--record", rec.string()}, tmp.path() / "run");
  // Until the first skill has started (media 6.6 s, under 2 s of wall time at 4x).
  for (int i = 0; i < 6000 && slurp(rec / "session.jsonl").find("intervention_start") == std::string::npos; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  REQUIRE(slurp(rec / "session.jsonl").find("intervention_start") != std::string::npos);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  ::kill(run.pid, SIGINT);
  CHECK(wait_exit(run, 60) == 130);
  check_video(rec);
  const json annotations = read_json(rec / "annotations.json");
  REQUIRE(annotations["interventions"].size() >= 1);  // the run the stop cancelled, to its end
  CHECK(annotations["interventions"][0]["skill"] == "move_resin_to_workplace");

  const Process replay = start(AURA_HOST_EXE, replay_args(rec, tmp.path() / "replay"), tmp.path() / "replay");
  REQUIRE(wait_exit(replay, 300) == 0);
  const Process eval = start(AURA_EVAL_EXE, {"score", "--gt", (rec / "annotations.json").string(), "--pred",
                                             (tmp.path() / "replay" / "predicted_track.json").string()}, tmp.path() / "eval");
  CHECK(wait_exit(eval, 60) == 0);
  INFO(slurp(eval.err));
  CHECK(ascore(slurp(eval.out)) >= 0.0);
}

TEST_CASE("SIGKILL mid-recording leaves a workspace.mkv that --source replays, up to about its last second") {
  aura::test::TempDir tmp;
  const fs::path rec = tmp.path() / "rec";
  const Process run = start(AURA_HOST_EXE, {"--task", kTask, "--speed", "4", "--record", rec.string()}, tmp.path() / "run");
  for (int i = 0; i < 6000 && slurp(rec / "session.jsonl").find("intervention_start") == std::string::npos; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  std::this_thread::sleep_for(std::chrono::milliseconds(2000));
  ::kill(run.pid, SIGKILL);
  REQUIRE(wait_exit(run, 30) == -SIGKILL);
  CHECK_FALSE(fs::exists(rec / "workspace.mp4"));  // never closed: no MP4 was written
  REQUIRE(fs::exists(rec / "workspace.mkv"));
  const auto times = aura::test::read_h5(rec / "signals.h5", "/video/workspace/t").values;  // flushed once a second
  REQUIRE(times.size() > 50);
  const int frames = decoded_frames(rec / "workspace.mkv");
  INFO(frames << " frames decode, " << times.size() << " frame times flushed");
  CHECK(frames >= static_cast<int>(times.size()) - 10);  // the twin's 10 fps: at most a second behind

  const Process replay = start(AURA_HOST_EXE, replay_args(rec, tmp.path() / "replay"), tmp.path() / "replay");
  REQUIRE(wait_exit(replay, 300) == 0);
  const json summary = read_json(tmp.path() / "replay" / "summary.json");
  CHECK(summary["cycles"].get<int>() >= frames - 1);
  CHECK(summary["source"]["location"] == rec.string());
}

TEST_CASE("an unwritable --record folder is a clear error and the run goes on") {
  aura::test::TempDir tmp;
  std::ofstream(tmp.path() / "a_file") << "x";
  const fs::path rec = tmp.path() / "a_file" / "rec";
  const Process run = start(AURA_HOST_EXE, {"--task", kTask, "--speed", "0", "--max-cycles", "40", "--record", rec.string()},
                            tmp.path() / "run");
  CHECK(wait_exit(run, 120) == 0);
  const std::string err = slurp(run.err);
  CHECK(err.find(rec.string() + ": cannot create the episode folder") != std::string::npos);
  CHECK(err.find("the run goes on without recording") != std::string::npos);
  CHECK(slurp(run.out).find("run ended: max_cycles, 40 cycles") != std::string::npos);
}

TEST_CASE("a full disk stops the recording with a clear error and the run goes on") {
  aura::test::TempDir tmp;
  const fs::path mnt = tmp.path() / "small";
  fs::create_directories(mnt);
  if (::mount("tmpfs", mnt.c_str(), "tmpfs", 0, "size=1m") != 0) {
    WARN("cannot mount a tmpfs here (not root?): the full-disk case is not run");
    return;
  }
  const Process run = start(AURA_HOST_EXE, {"--task", kTask, "--speed", "0", "--max-cycles", "600", "--record",
                                            (mnt / "rec").string(), "--out", (tmp.path() / "run").string()},
                            tmp.path() / "run");
  const int code = wait_exit(run, 300);
  ::umount2(mnt.c_str(), MNT_DETACH);
  CHECK(code == 0);
  const std::string err = slurp(run.err);
  CHECK(err.find("the recording stopped early") != std::string::npos);
  CHECK((err.find("disk is full") != std::string::npos || err.find("No space left") != std::string::npos));
  CHECK(slurp(run.out).find("run ended: max_cycles, 600 cycles") != std::string::npos);
  CHECK(read_json(tmp.path() / "run" / "summary.json")["stopped_by"] == "max_cycles");
}
