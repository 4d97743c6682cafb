// The episode recorder (docs/performance.md, "Recording"):
//  - BM_RecordTwoCamerasCycle: what the cycle thread pays per tick to hand two 640x480
//    frames to the recorder (the copy and the queue; a live recording drops when the encoders
//    fall behind, so this is the loop's cost);
//  - BM_RecordTwoCamerasEncoded: a tick of two 640x480 frames through to the MP4s, waiting
//    for the encoders (what an offline re-encode pays per frame pair; the encoders' threads'
//    work is in the wall time, CPU time shows the calling thread only);
//  - BM_RecordJointStates500Hz: one second of robot state at 500 Hz (joint positions,
//    velocities, forward kinematics for the TCP pose, gripper) into signals.h5, flushed.
#include <benchmark/benchmark.h>

#include <unistd.h>

#include <filesystem>

#include <opencv2/imgproc.hpp>

#include "aura/record/recorder.hpp"

namespace fs = std::filesystem;
using aura::record::Recorder;
using aura::record::RecorderOptions;

namespace {

fs::path scratch(const char* name) {
  const fs::path dir = fs::temp_directory_path() / ("aura-bench-" + std::to_string(::getpid()) + "-" + name);
  fs::remove_all(dir);
  return dir;
}

std::vector<cv::Mat> frames(int n) {
  std::vector<cv::Mat> out;
  for (int i = 0; i < n; ++i) {
    cv::Mat m(480, 640, CV_8UC3, cv::Scalar(90, 100, 110));
    cv::circle(m, {50 + 10 * i, 240}, 40, {0, 0, 255}, -1);
    cv::rectangle(m, {300, 100 + 5 * i}, {400, 200 + 5 * i}, {255, 0, 0}, -1);
    out.push_back(m);
  }
  return out;
}

void record_two_cameras(benchmark::State& state, bool block) {
  const fs::path dir = scratch(block ? "encoded" : "cycle");
  const auto images = frames(30);
  std::uint64_t dropped = 0, written = 0;
  {
    RecorderOptions o;
    o.dir = dir;
    o.fps = 30.0;
    o.block_when_full = block;
    o.queue_frames = block ? 32 : 256;  // the cycle case: room for every frame, so each is copied and queued
    o.min_free_bytes = 0;
    Recorder r(o);
    std::size_t i = 0;
    double t = 0.0;
    for (auto _ : state) {
      r.frame("workspace", images[i % images.size()], t);
      r.frame("wrist", images[(i + 7) % images.size()], t);
      r.tick(t);
      ++i;
      t += 1.0 / 30.0;
    }
    r.finish();
    const auto s = r.summary();
    dropped = s["frames_dropped"].get<std::uint64_t>();
    for (const auto& [name, stream] : s["streams"].items()) written += stream["frames_written"].get<std::uint64_t>();
  }
  state.counters["frames_written"] = static_cast<double>(written);
  state.counters["frames_dropped"] = static_cast<double>(dropped);
  fs::remove_all(dir);
}

void BM_RecordTwoCamerasCycle(benchmark::State& state) { record_two_cameras(state, false); }
void BM_RecordTwoCamerasEncoded(benchmark::State& state) { record_two_cameras(state, true); }

void BM_RecordJointStates500Hz(benchmark::State& state) {
  const fs::path dir = scratch("joints");
  {
    RecorderOptions o;
    o.dir = dir;
    o.min_free_bytes = 0;
    o.flush_period = std::chrono::milliseconds(0);  // flush at every tick: once per second of data here
    Recorder r(o);
    double t = 0.0;
    for (auto _ : state) {
      for (int k = 0; k < 500; ++k) {
        const double a = 0.001 * static_cast<double>(k);
        r.robot_state(t, {a, -1.57 + a, 1.57, -1.57, -1.57, a}, 0.0);
        t += 0.002;
      }
      r.tick(t);
    }
    r.finish();
  }
  state.SetItemsProcessed(state.iterations() * 500);
  fs::remove_all(dir);
}

}  // namespace

BENCHMARK(BM_RecordTwoCamerasCycle)->Unit(benchmark::kMicrosecond)->Iterations(120)->Repetitions(5);
BENCHMARK(BM_RecordTwoCamerasEncoded)->Unit(benchmark::kMicrosecond)->Iterations(300)->Repetitions(5)->UseRealTime();
BENCHMARK(BM_RecordJointStates500Hz)->Unit(benchmark::kMicrosecond)->Iterations(20)->Repetitions(5);
