// aura/source/frame_source.hpp -- where frames (and timed events) come from.
//
// A FrameSource yields FrameSets in media-time order: the frames of every stream due at
// one tick plus the recorded events (utterances, gestures, ...) that fall before it.
// Kinds: a video file (any FFmpeg format, opened with cv::CAP_FFMPEG), a camera index, an
// image folder, and an episode folder (episodes/<id>/: workspace video, optional wrist
// video, annotations.json, events.jsonl). Offline sources timestamp frames by frame index
// and frame rate (never by decoder-reported times), so runs are reproducible. Other kinds
// register a scheme in a SourceRegistry (aura/source/registry.hpp): the workspace twin
// (aura/twin/source.hpp, spec "twin[:...]") renders the task live and reacts to the robot
// through observe().
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

namespace aura::task {
struct Task;
}

namespace aura::source {

struct StreamFrame {
  std::string stream;  // "workspace", "wrist", ...
  std::uint64_t sequence = 0;
  cv::Mat image;       // BGR8
};

struct FrameSet {
  std::int64_t t_ns = 0;      // media time (offline) or time since start (live)
  std::uint64_t index = 0;    // tick index within the source
  std::vector<StreamFrame> frames;
  std::vector<nlohmann::json> events;  // events with t <= this tick, not delivered before
};

struct SourceInfo {
  std::string kind;         // "video", "camera", "images", "pattern", "episode"
  std::string location;     // what the user gave
  double fps = 0.0;
  bool live = false;        // a camera: frames arrive in wall time
  std::optional<double> duration_s;     // known length (offline)
  std::optional<std::filesystem::path> annotations;  // episode annotations.json
  // Event types that are for monitors only (ground truth, simulator sensor streams): the
  // runtime delivers them to monitors, which turn them into evidence, and never writes them
  // to the world model's events.
  std::vector<std::string> monitor_only_events;
};

// What the host's robot does, as the runtime sees it after each committed cycle.
struct RobotObservation {
  double t = 0.0;
  std::uint64_t run = 0;     // the running skill's run id (0: the robot is idle)
  std::string skill;         // the running skill
  nlohmann::json parameters = nlohmann::json::object();
  double start_t = 0.0;      // when the running skill started
  std::string last_state;    // the most recently finished run: succeeded|failed|cancelled|... ("" none)
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  // The next tick, or nullopt at the end of the media.
  virtual std::optional<FrameSet> next() = 0;
  virtual const SourceInfo& info() const = 0;
  // Called by the runtime after every committed cycle (cycle thread). Recordings ignore it;
  // the twin's performer reacts to what the robot does.
  virtual void observe(const RobotObservation&) {}
  // Ground truth the source itself knows at the end of a run, as annotations.json holds it
  // (the twin's expert track); nullopt when it has none (episodes name a file instead).
  virtual std::optional<nlohmann::json> ground_truth() const { return std::nullopt; }
};

struct SourceOptions {
  double image_folder_fps = 10.0;  // images carry no rate of their own
  double camera_fps = 30.0;
  const task::Task* task = nullptr;  // the task being run (the twin needs it)
};

// Opens `spec` through the process's source registry (registry.hpp): a registered scheme
// ("camera:N", "pattern:WxH@FPS[:SECONDS]", and what the composition root added, e.g.
// "twin[:key=value,...]"), else a path: a directory holding workspace.* (episode), a
// directory of images, or a video file. Throws std::runtime_error naming the spec or path
// and what is wrong.
std::unique_ptr<FrameSource> open_source(const std::string& spec, const SourceOptions& options = {});

// Reads an events.jsonl file: one JSON object per line with a numeric "t" (seconds).
// Returns them sorted by t (stable). Errors name the file and line.
std::vector<nlohmann::json> read_events_jsonl(const std::filesystem::path& file);

}  // namespace aura::source
