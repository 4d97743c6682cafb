// The recorder's files read back by independent readers: each MP4 decoded with OpenCV has as
// many frames as signals.h5 has timestamps for it; the robot signals have their rows, the
// velocity difference and the UR5 forward kinematics; annotations.json loads with aura-eval's
// reader. Live drops are counted; a process killed mid-recording leaves the flushed signals
// and annotations readable; an unwritable folder throws a clear error; a full disk (a real
// 1 MiB tmpfs, when this process may mount one) stops recording without throwing.
#include <catch2/catch.hpp>

#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <fstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "aura/action/kinematics.hpp"
#include "aura/eval/track.hpp"
#include "aura/record/recorder.hpp"
#include "h5_read.hpp"
#include "temp_dir.hpp"

namespace fs = std::filesystem;
using aura::record::Recorder;
using aura::record::RecorderOptions;
using aura::test::read_h5;

namespace {

cv::Mat pattern(int w, int h, int i) {
  cv::Mat m(h, w, CV_8UC3, cv::Scalar::all(60));
  m.col(i % w).setTo(cv::Scalar(255, 255, 255));
  cv::putText(m, std::to_string(i), {20, 60}, cv::FONT_HERSHEY_SIMPLEX, 1.5, {0, 255, 0}, 3);
  return m;
}

int decoded_frames(const fs::path& file) {
  cv::VideoCapture capture(file.string(), cv::CAP_FFMPEG);
  if (!capture.isOpened()) return -1;
  int n = 0;
  cv::Mat frame;
  while (capture.read(frame) && !frame.empty()) ++n;
  return n;
}

nlohmann::json read_json(const fs::path& file) {
  std::ifstream in(file);
  return nlohmann::json::parse(in);
}

RecorderOptions options_for(const fs::path& dir) {
  RecorderOptions o;
  o.dir = dir;
  o.fps = 10.0;
  o.block_when_full = true;
  o.min_free_bytes = 0;
  o.source = "test";
  return o;
}

}  // namespace

TEST_CASE("two streams and the robot signals read back: MP4 frames match their timestamps") {
  aura::test::TempDir tmp;
  const fs::path dir = tmp.path() / "ep";
  {
    Recorder r(options_for(dir));
    for (int i = 0; i < 40; ++i) {
      const double t = i * 0.1;
      r.frame("workspace", pattern(640, 480, i), t);
      if (i % 2 == 0) r.frame("wrist", pattern(320, 240, i), t);
      r.robot_state(t, {0.01 * i, -1.57, 1.57, -1.57, -1.57, 0.0}, i >= 20 ? 1.0 : 0.0);
      if (i == 5) r.intervention_start("move_resin_to_workplace", t);
      if (i == 25) r.intervention_end("move_resin_to_workplace", t, "succeeded");
      r.source_event({{"t", t}, {"type", "tick"}, {"i", i}});
      r.tick(t);
    }
    r.finish();
    CHECK_FALSE(r.failed());
  }
  const auto ws_t = read_h5(dir / "signals.h5", "/video/workspace/t");
  const auto wr_t = read_h5(dir / "signals.h5", "/video/wrist/t");
  CHECK(decoded_frames(dir / "workspace.mp4") == 40);
  CHECK(decoded_frames(dir / "wrist.mp4") == 20);
  REQUIRE(ws_t.values.size() == 40);
  REQUIRE(wr_t.values.size() == 20);
  for (std::size_t i = 0; i < 40; ++i) CHECK(ws_t.values[i] == Approx(0.1 * static_cast<double>(i)));
  CHECK(wr_t.values[1] == Approx(0.2));

  const auto q = read_h5(dir / "signals.h5", "/robot/joint_positions");
  const auto qd = read_h5(dir / "signals.h5", "/robot/joint_velocities");
  const auto tcp = read_h5(dir / "signals.h5", "/robot/tcp_pose");
  const auto gripper = read_h5(dir / "signals.h5", "/robot/gripper");
  const auto t = read_h5(dir / "signals.h5", "/robot/t");
  REQUIRE(q.dims == std::vector<unsigned long long>{40, 6});
  CHECK(q.unit == "rad");
  CHECK(t.dims == std::vector<unsigned long long>{40});
  CHECK(qd.values[6 * 10 + 0] == Approx(0.1));  // 0.01 rad per 0.1 s
  CHECK(qd.values[6 * 10 + 1] == Approx(0.0));
  CHECK(gripper.values[19] == 0.0);
  CHECK(gripper.values[20] == 1.0);
  aura::action::Joints j;
  j << 0.39, -1.57, 1.57, -1.57, -1.57, 0.0;
  const auto fk = aura::action::ur5::forward(j);
  REQUIRE(tcp.dims == std::vector<unsigned long long>{40, 7});
  CHECK(tcp.values[7 * 39 + 0] == Approx(fk.translation().x()).margin(1e-9));
  CHECK(tcp.values[7 * 39 + 2] == Approx(fk.translation().z()).margin(1e-9));

  const auto annotations = aura::eval::load_annotations((dir / "annotations.json").string());
  REQUIRE(annotations.interventions.size() == 1);
  CHECK(annotations.interventions[0].skill == "move_resin_to_workplace");
  CHECK(annotations.interventions[0].start == Approx(0.5));
  CHECK(annotations.interventions[0].end == Approx(2.5));
  CHECK(annotations.duration == Approx(4.0));
  const auto summary = read_json(dir / "summary.json");
  CHECK(summary["final"] == true);
  CHECK(summary["streams"]["workspace"]["frames_written"] == 40);
  CHECK(summary["frames_dropped"] == 0);
  CHECK(summary["source_events"] == 40);
}

TEST_CASE("a live recording drops frames the encoder cannot take and counts them") {
  aura::test::TempDir tmp;
  RecorderOptions o = options_for(tmp.path() / "ep");
  o.block_when_full = false;
  o.queue_frames = 1;
  Recorder r(o);
  const cv::Mat frame = pattern(640, 480, 3);
  for (int i = 0; i < 300; ++i) r.frame("workspace", frame, i * 0.1);
  r.finish();
  const auto summary = read_json(tmp.path() / "ep" / "summary.json");
  const auto written = summary["streams"]["workspace"]["frames_written"].get<int>();
  const auto dropped = summary["streams"]["workspace"]["frames_dropped"].get<int>();
  CHECK(dropped > 0);
  CHECK(written + dropped == 300);
  CHECK(summary["frames_dropped"] == dropped);
  CHECK(decoded_frames(tmp.path() / "ep" / "workspace.mp4") == written);
  CHECK(read_h5(tmp.path() / "ep" / "signals.h5", "/video/workspace/t").values.size() == static_cast<std::size_t>(written));
}

TEST_CASE("a process killed mid-recording leaves the flushed signals, events and annotations readable") {
  aura::test::TempDir tmp;
  const fs::path dir = tmp.path() / "ep";
  const pid_t child = ::fork();
  if (child == 0) {
    RecorderOptions o = options_for(dir);
    o.flush_period = std::chrono::milliseconds(0);
    auto* r = new Recorder(o);  // never destroyed: the process dies recording
    for (int i = 0; i < 50; ++i) {
      r->robot_state(i * 0.002, {0.001 * i, 0, 0, 0, 0, 0}, 0.0);
      if (i == 10) r->intervention_start("a_skill", i * 0.002);
      if (i == 30) r->intervention_end("a_skill", i * 0.002, "succeeded");
      r->source_event({{"t", i * 0.002}, {"type", "x"}});
      r->tick(i * 0.002);
    }
    ::_exit(0);
  }
  int status = 0;
  ::waitpid(child, &status, 0);
  REQUIRE(WIFEXITED(status));
  const auto q = read_h5(dir / "signals.h5", "/robot/joint_positions");
  CHECK(q.dims[0] >= 49);  // flushed at every tick; the last row may not be
  const auto annotations = aura::eval::load_annotations((dir / "annotations.json").string());
  REQUIRE(annotations.interventions.size() == 1);
  CHECK(annotations.interventions[0].skill == "a_skill");
  std::ifstream events(dir / "events.jsonl");
  int lines = 0;
  for (std::string line; std::getline(events, line);) {
    CHECK_NOTHROW(nlohmann::json::parse(line));
    ++lines;
  }
  CHECK(lines == 50);
}

TEST_CASE("an unwritable folder is a clear error from the constructor") {
  aura::test::TempDir tmp;
  std::ofstream(tmp.path() / "a_file") << "x";
  const fs::path dir = tmp.path() / "a_file" / "ep";
  REQUIRE_THROWS_WITH(Recorder(options_for(dir)),
                      Catch::Contains(dir.string()) && Catch::Contains("cannot create the episode folder"));
}

TEST_CASE("a full disk stops the recording with a clear error, and later calls do nothing") {
  aura::test::TempDir tmp;
  const fs::path mnt = tmp.path() / "small";
  fs::create_directories(mnt);
  if (::mount("tmpfs", mnt.c_str(), "tmpfs", 0, "size=1m") != 0) {
    WARN("cannot mount a tmpfs here (not root?): the full-disk case is not run");
    return;
  }
  {
    RecorderOptions o = options_for(mnt / "ep");
    o.flush_period = std::chrono::milliseconds(0);
    Recorder r(o);
    cv::Mat noise(480, 640, CV_8UC3);
    for (int i = 0; i < 400 && !r.failed(); ++i) {
      cv::randu(noise, cv::Scalar::all(0), cv::Scalar::all(255));  // incompressible: fills the disk fast
      r.frame("workspace", noise, i * 0.1);
      for (int k = 0; k < 20; ++k) r.session_event({{"t", i * 0.1}, {"type", "filler"}, {"text", std::string(400, 'x')}});
      r.robot_state(i * 0.1, {0.0, 0, 0, 0, 0, 0}, 0.0);
      r.tick(i * 0.1);
    }
    REQUIRE(r.failed());
    INFO(*r.error());
    CHECK((r.error()->find("No space left") != std::string::npos || r.error()->find("disk is full") != std::string::npos));
    CHECK_NOTHROW(r.frame("workspace", noise, 100.0));
    CHECK_NOTHROW(r.robot_state(100.0, {0.0, 0, 0, 0, 0, 0}, 0.0));
    CHECK_NOTHROW(r.finish());
    CHECK(r.summary()["error"].is_string());
  }
  ::umount(mnt.c_str());
}
