// aura/record/recorder_tap.hpp -- the recorder beside a run (aura-host ... --record DIR).
//
// A runtime::CycleTap that feeds a Recorder: every frame of the run's source (each stream:
// workspace, wrist), the source's events (events.jsonl); from the evidence rows the robot's
// telemetry (extensions.robot.joints / gripper, which the prog executor reports at its
// evidence_rate_hz: the robot state rate) and the world events (utterances, gestures, robot
// stops, skill_started / skill_<state> and the teleoperator's intervention_label_start /
// _end, which become labeled interventions); every decision (session.jsonl). At the run's
// end the interventions are the run's skill runs as summary.json lists them (with their
// arguments) and its teleop.interventions, and the source's ground truth adds its steps.
// A second camera (add_wrist_source) is read on its own thread into wrist.mp4. The robot's
// speech audio is written to its WAV files on a thread of its own, so a slow disk never
// holds the cycle; finished() waits for the last one.
// THREAD: the CycleTap methods on the cycle thread (aura/runtime/cycle_tap.hpp).
#pragma once

#include <atomic>
#include <condition_variable>
#include <deque>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "aura/record/recorder.hpp"
#include "aura/runtime/cycle_tap.hpp"
#include "aura/source/frame_source.hpp"

namespace aura::record {

class RecorderTap final : public runtime::CycleTap {
 public:
  explicit RecorderTap(RecorderOptions options);  // throws like Recorder's constructor
  ~RecorderTap() override;

  // The run's source, once it is open: its rate becomes the MP4s' rate.
  void set_source(const source::SourceInfo& info);
  // Reads `wrist` (its "workspace" stream) on a thread into wrist.mp4, timed from when the
  // run's first frame arrives; a source that is not live is paced at its own rate.
  void add_wrist_source(std::unique_ptr<source::FrameSource> wrist);

  void frames(const source::FrameSet& frames, double t) noexcept override;
  void row(std::string_view file, const nlohmann::json& row) noexcept override;
  void finished(const runtime::RunResult& result) noexcept override;
  // The robot's speech: speech/robot_<n>_t<t>.wav in the episode and a session event
  // {"type": "robot_speech_audio", "t", "text", "wav": "speech/...", "duration_s"}.
  void speech(const std::string& text, double t, double duration_s, std::shared_ptr<const std::string> wav) noexcept override;

  Recorder& recorder() { return recorder_; }

 private:
  struct SpeechFile {
    std::filesystem::path path;
    std::shared_ptr<const std::string> wav;  // the voice's WAV bytes
  };

  void evidence(const nlohmann::json& row);
  void read_wrist();
  void write_speech();
  void stop_speech_writer();

  Recorder recorder_;
  std::unique_ptr<source::FrameSource> wrist_;
  std::uint64_t speech_count_ = 0;
  std::atomic<bool> stop_{false};
  std::atomic<bool> started_{false};
  std::thread wrist_thread_;
  std::mutex speech_mutex_;
  std::condition_variable speech_cv_;
  std::deque<SpeechFile> speech_queue_;
  bool speech_done_ = false;
  std::thread speech_thread_;  // started with the first speech
};

}  // namespace aura::record
