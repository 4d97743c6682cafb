// aura/record/recorder.hpp -- the episode recorder (aura-host ... --record DIR; docs/recording.md).
//
// Writes an episode folder that `aura-host --source DIR` and `aura-eval` read as they are:
//   workspace.mp4, wrist.mp4  each camera stream (VideoTrack: MPEG-4 part 2), one file a stream
//                             (<stream>.mkv while recording)
//   signals.h5                /robot/{t, joint_positions, joint_velocities, tcp_pose, gripper}
//                             at the robot state rate, and /video/<stream>/t, the media time
//                             of every frame in the MP4 (SignalFile)
//   events.jsonl              the source's timed events (what --source DIR delivers again)
//   session.jsonl             what happened in the run: world events, decisions, skill runs
//                             as labeled intervention_start / intervention_end
//   annotations.json          duration and the interventions (the skill runs and the teleoperator's labels), the format
//                             aura-eval and --source read (docs/evaluation.md)
//   summary.json              frames written and dropped per stream, robot samples, events,
//                             and the error that stopped the recording, if one did
// Durability: JSONL lines go to the kernel whole as they come; signals.h5 and
// annotations.json are flushed / rewritten (tmp + rename) every flush period; the videos are
// Matroska flushed every packet while recording (a killed process leaves them readable up
// to about the last second) and become MP4s in finish() (the run's end, Ctrl-C, SIGTERM).
// Failures: the folder or a file that cannot be created throws from the constructor. Later,
// a failed write, an encoder that cannot open, or less than min_free_bytes left on the disk
// stops the recording (error(), logged once, in summary.json when it can still be written);
// every call after that is a no-op: nothing here throws or blocks the caller's run for long.
// THREAD: frame() from any thread (the cycle, a second camera's reader); the rest from one
// thread (the cycle).
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "aura/record/signal_file.hpp"
#include "aura/record/video_track.hpp"

namespace aura::record {

struct RecorderOptions {
  std::filesystem::path dir;
  double fps = 10.0;                // the rate written into the MP4s (the source's)
  bool block_when_full = false;     // offline: wait for the encoder; live: drop and count
  std::size_t queue_frames = 32;    // per stream
  std::chrono::milliseconds flush_period{1000};
  std::uint64_t min_free_bytes = std::uint64_t{32} << 20;  // stop recording below this much free disk
  std::string source;               // what is recorded, for summary.json
};

struct Intervention {
  std::string skill;
  double start = 0.0;
  double end = 0.0;
  nlohmann::json parameters = nlohmann::json::object();
};

class Recorder {
 public:
  explicit Recorder(RecorderOptions options);
  ~Recorder();  // finish() if not done
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  void set_fps(double fps);  // before the first frame
  void frame(const std::string& stream, const cv::Mat& image, double t);
  // Joint positions (rad) and gripper (0 open .. 1 closed) at time t (s); the velocities
  // are the difference to the previous sample, the TCP pose the UR5's forward kinematics.
  void robot_state(double t, const std::array<double, 6>& q, double gripper);
  void source_event(const nlohmann::json& event);   // an object with "t"
  void session_event(const nlohmann::json& event);  // an object with "t" and "type"
  void intervention_start(const std::string& skill, double t);
  void intervention_end(const std::string& skill, double t, const std::string& state);
  // Flushes what is due (signals, annotations) and checks the disk; call once a cycle.
  void tick(double t);
  // Finalizes the videos, signals and annotations. `interventions` replaces the ones seen
  // live (the run's own account, with the skills' arguments) when given; `ground_truth`
  // adds the source's steps and state_keyframes (the twin's) to annotations.json.
  void finish(std::optional<std::vector<Intervention>> interventions = std::nullopt,
              const std::optional<nlohmann::json>& ground_truth = std::nullopt);

  bool failed() const;
  std::optional<std::string> error() const;
  nlohmann::json summary() const;  // what summary.json holds
  const std::filesystem::path& dir() const { return options_.dir; }

 private:
  struct JsonlFile {
    std::filesystem::path path;
    int fd = -1;
    std::uint64_t lines = 0;
  };
  struct Stream {
    std::unique_ptr<VideoTrack> track;
    int timestamps = -1;  // dataset id
    std::uint64_t pushed = 0, dropped_before_open = 0;
  };
  JsonlFile open_jsonl(const std::string& name);
  void write_line(JsonlFile& file, const nlohmann::json& value);
  void write_json(const std::string& name, const nlohmann::json& value);
  void fail(const std::string& message);
  void flush_signals();
  void check_disk();
  nlohmann::json annotations(const std::optional<nlohmann::json>& ground_truth) const;
  Stream* stream(const std::string& name);

  RecorderOptions options_;
  mutable std::mutex mutex_;  // streams_, error_
  std::map<std::string, Stream> streams_;
  std::optional<std::string> error_;
  bool finished_ = false;
  std::unique_ptr<SignalFile> signals_;
  int robot_t_ = -1, robot_q_ = -1, robot_qd_ = -1, robot_tcp_ = -1, robot_gripper_ = -1;
  std::optional<std::pair<double, std::array<double, 6>>> last_q_;
  JsonlFile events_, session_;
  std::vector<Intervention> interventions_;
  std::map<std::string, double> open_interventions_;  // skill -> start
  bool annotations_dirty_ = true;
  double last_t_ = 0.0;
  std::chrono::steady_clock::time_point next_flush_;
};

}  // namespace aura::record
