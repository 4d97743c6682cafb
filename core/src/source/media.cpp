// The media sources: video files, cameras, image folders, generated patterns and episode
// folders (aura/source/frame_source.hpp), and the events.jsonl reader.
#include "aura/source/frame_source.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "aura/source/registry.hpp"

namespace aura::source {
namespace fs = std::filesystem;

namespace {

constexpr std::int64_t kNsPerSecond = 1'000'000'000;

std::int64_t frame_time_ns(std::uint64_t index, double fps) {
  return static_cast<std::int64_t>(static_cast<double>(index) * 1e9 / fps + 0.5);
}

bool is_image(const fs::path& p) {
  static const std::array<std::string, 6> exts{".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff"};
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return std::find(exts.begin(), exts.end(), ext) != exts.end();
}

// A decoded video stream with frame-index timestamps.
class VideoStream {
 public:
  VideoStream(const fs::path& path, std::string stream) : stream_(std::move(stream)) {
    if (!fs::exists(path)) throw std::runtime_error(path.string() + ": no such video file");
    capture_.open(path.string(), cv::CAP_FFMPEG);
    if (!capture_.isOpened())
      throw std::runtime_error(path.string() + ": FFmpeg cannot open it as a video");
    fps_ = capture_.get(cv::CAP_PROP_FPS);
    if (!(fps_ > 0.0 && fps_ < 1000.0))
      throw std::runtime_error(path.string() + ": the video reports no usable frame rate");
    const double count = capture_.get(cv::CAP_PROP_FRAME_COUNT);
    if (count > 0) frame_count_ = static_cast<std::uint64_t>(count);
  }

  // Decodes the next frame; false at the end.
  bool read(StreamFrame& out, std::int64_t& t_ns) {
    cv::Mat image;
    if (!capture_.read(image) || image.empty()) return false;
    out.stream = stream_;
    out.sequence = next_;
    out.image = std::move(image);
    t_ns = frame_time_ns(next_, fps_);
    ++next_;
    return true;
  }

  double fps() const { return fps_; }
  std::optional<double> duration_s() const {
    if (frame_count_ == 0) return std::nullopt;
    return static_cast<double>(frame_count_) / fps_;
  }

 private:
  cv::VideoCapture capture_;
  std::string stream_;
  double fps_ = 0.0;
  std::uint64_t frame_count_ = 0;
  std::uint64_t next_ = 0;
};

class VideoFileSource final : public FrameSource {
 public:
  explicit VideoFileSource(const fs::path& path) : video_(path, "workspace") {
    info_.kind = "video";
    info_.location = path.string();
    info_.fps = video_.fps();
    info_.duration_s = video_.duration_s();
  }
  std::optional<FrameSet> next() override {
    FrameSet set;
    StreamFrame frame;
    if (!video_.read(frame, set.t_ns)) return std::nullopt;
    set.index = frame.sequence;
    set.frames.push_back(std::move(frame));
    return set;
  }
  const SourceInfo& info() const override { return info_; }

 private:
  VideoStream video_;
  SourceInfo info_;
};

class CameraSource final : public FrameSource {
 public:
  CameraSource(int index, double fps) : start_(std::chrono::steady_clock::now()) {
    capture_.open(index, cv::CAP_ANY);
    if (!capture_.isOpened())
      throw std::runtime_error("camera:" + std::to_string(index) + ": cannot open the camera");
    capture_.set(cv::CAP_PROP_FPS, fps);
    const double reported = capture_.get(cv::CAP_PROP_FPS);
    info_.kind = "camera";
    info_.location = "camera:" + std::to_string(index);
    info_.fps = reported > 0 ? reported : fps;
    info_.live = true;
  }
  std::optional<FrameSet> next() override {
    StreamFrame frame;
    if (!capture_.read(frame.image) || frame.image.empty()) return std::nullopt;
    FrameSet set;
    set.t_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                   std::chrono::steady_clock::now() - start_).count();
    set.index = next_;
    frame.stream = "workspace";
    frame.sequence = next_++;
    set.frames.push_back(std::move(frame));
    return set;
  }
  const SourceInfo& info() const override { return info_; }

 private:
  cv::VideoCapture capture_;
  std::chrono::steady_clock::time_point start_;
  std::uint64_t next_ = 0;
  SourceInfo info_;
};

class ImageFolderSource final : public FrameSource {
 public:
  ImageFolderSource(const fs::path& dir, double fps) {
    if (!(fps > 0.0)) throw std::runtime_error(dir.string() + ": image folder rate must be > 0");
    for (const auto& entry : fs::directory_iterator(dir))
      if (entry.is_regular_file() && is_image(entry.path())) files_.push_back(entry.path());
    std::sort(files_.begin(), files_.end());
    if (files_.empty())
      throw std::runtime_error(dir.string() +
                               ": no images (.png .jpg .jpeg .bmp .tif) and no workspace video");
    info_.kind = "images";
    info_.location = dir.string();
    info_.fps = fps;
    info_.duration_s = static_cast<double>(files_.size()) / fps;
  }
  std::optional<FrameSet> next() override {
    if (next_ >= files_.size()) return std::nullopt;
    const fs::path& file = files_[next_];
    StreamFrame frame;
    frame.image = cv::imread(file.string(), cv::IMREAD_COLOR);
    if (frame.image.empty()) throw std::runtime_error(file.string() + ": cannot decode image");
    frame.stream = "workspace";
    frame.sequence = next_;
    FrameSet set;
    set.index = next_;
    set.t_ns = frame_time_ns(next_, info_.fps);
    set.frames.push_back(std::move(frame));
    ++next_;
    return set;
  }
  const SourceInfo& info() const override { return info_; }

 private:
  std::vector<fs::path> files_;
  std::size_t next_ = 0;
  SourceInfo info_;
};

// A generated test pattern (a bar sweeping over a grey field): for smoke runs and
// benchmarks that must not pay for decoding.
class PatternSource final : public FrameSource {
 public:
  PatternSource(int width, int height, double fps, std::optional<double> seconds)
      : width_(width), height_(height) {
    info_.kind = "pattern";
    info_.location = "pattern";
    info_.fps = fps;
    info_.duration_s = seconds;
    if (seconds) frames_ = static_cast<std::uint64_t>(*seconds * fps + 0.5);
  }
  std::optional<FrameSet> next() override {
    if (frames_ && next_ >= *frames_) return std::nullopt;
    StreamFrame frame;
    frame.stream = "workspace";
    frame.sequence = next_;
    frame.image = cv::Mat(height_, width_, CV_8UC3, cv::Scalar::all(96));
    const int x = static_cast<int>(next_ % static_cast<std::uint64_t>(width_));
    frame.image.col(x).setTo(cv::Scalar(255, 255, 255));
    FrameSet set;
    set.index = next_;
    set.t_ns = frame_time_ns(next_, info_.fps);
    set.frames.push_back(std::move(frame));
    ++next_;
    return set;
  }
  const SourceInfo& info() const override { return info_; }

 private:
  int width_, height_;
  std::optional<std::uint64_t> frames_;
  std::uint64_t next_ = 0;
  SourceInfo info_;
};

// "pattern:640x480@30" or "pattern:640x480@30:60" (60 s).
std::unique_ptr<FrameSource> open_pattern(const std::string& spec) {
  int width = 0, height = 0;
  double fps = 0, seconds = 0;
  char tail = 0;
  constexpr std::string_view prefix = "pattern:";
  const std::string body = spec.rfind(prefix, 0) == 0 ? spec.substr(prefix.size()) : "";
  const int n = std::sscanf(body.c_str(), "%dx%d@%lf:%lf%c", &width, &height, &fps, &seconds, &tail);
  const bool ok = (n == 3 || n == 4) && width > 0 && height > 0 && width <= 8192 && height <= 8192 &&
                  fps > 0 && fps <= 1000 && (n == 3 || seconds > 0);
  if (!ok) throw std::runtime_error("--source " + spec + ": expected pattern:WxH@FPS[:SECONDS]");
  return std::make_unique<PatternSource>(width, height, fps, n == 4 ? std::optional<double>(seconds) : std::nullopt);
}

std::optional<fs::path> find_stream_video(const fs::path& dir, const std::string& stem) {
  for (const char* ext : {".mp4", ".mkv", ".avi", ".mov", ".webm"}) {
    fs::path p = dir / (stem + ext);
    if (fs::exists(p)) return p;
  }
  return std::nullopt;
}

// An episode: the workspace video drives the ticks; the wrist video (if any) contributes
// its latest frame at or before each tick; events are delivered at their time.
class EpisodeSource final : public FrameSource {
 public:
  explicit EpisodeSource(const fs::path& dir) {
    auto workspace = find_stream_video(dir, "workspace");
    if (!workspace) throw std::runtime_error(dir.string() + ": episode has no workspace.mp4");
    workspace_ = std::make_unique<VideoStream>(*workspace, "workspace");
    if (auto wrist = find_stream_video(dir, "wrist")) {
      wrist_ = std::make_unique<VideoStream>(*wrist, "wrist");
    }
    if (fs::exists(dir / "events.jsonl")) events_ = read_events_jsonl(dir / "events.jsonl");
    info_.kind = "episode";
    info_.location = dir.string();
    info_.fps = workspace_->fps();
    info_.duration_s = workspace_->duration_s();
    if (fs::exists(dir / "annotations.json")) info_.annotations = dir / "annotations.json";
    // A recorded twin run: its step_state ground truth and its sensor streams are the
    // replay and sim_poses monitors' input.
    info_.monitor_only_events = {"step_state", "object_poses", "object_attributes"};
  }

  std::optional<FrameSet> next() override {
    FrameSet set;
    StreamFrame frame;
    if (!workspace_->read(frame, set.t_ns)) return std::nullopt;
    set.index = frame.sequence;
    set.frames.push_back(std::move(frame));
    add_wrist(set);
    while (next_event_ < events_.size() &&
           seconds_to_ns(events_[next_event_].at("t").get<double>()) <= set.t_ns) {
      set.events.push_back(events_[next_event_++]);
    }
    return set;
  }
  const SourceInfo& info() const override { return info_; }

 private:
  static std::int64_t seconds_to_ns(double s) {
    return static_cast<std::int64_t>(s * static_cast<double>(kNsPerSecond) + 0.5);
  }

  void add_wrist(FrameSet& set) {
    if (!wrist_) return;
    // Advance the wrist stream to the last frame at or before the tick.
    while (!wrist_done_ && (!pending_wrist_ || pending_wrist_t_ <= set.t_ns)) {
      if (pending_wrist_) latest_wrist_ = std::move(pending_wrist_);
      StreamFrame f;
      std::int64_t t = 0;
      if (wrist_->read(f, t)) {
        pending_wrist_ = std::move(f);
        pending_wrist_t_ = t;
      } else {
        pending_wrist_.reset();
        wrist_done_ = true;
      }
    }
    if (latest_wrist_) set.frames.push_back(*latest_wrist_);
  }

  std::unique_ptr<VideoStream> workspace_;
  std::unique_ptr<VideoStream> wrist_;
  std::optional<StreamFrame> latest_wrist_;
  std::optional<StreamFrame> pending_wrist_;
  std::int64_t pending_wrist_t_ = 0;
  bool wrist_done_ = false;
  std::vector<nlohmann::json> events_;
  std::size_t next_event_ = 0;
  SourceInfo info_;
};

}  // namespace

std::vector<nlohmann::json> read_events_jsonl(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error(file.string() + ": cannot open");
  std::vector<nlohmann::json> events;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    nlohmann::json event;
    try {
      event = nlohmann::json::parse(line);
    } catch (const nlohmann::json::exception& e) {
      throw std::runtime_error(file.string() + ":" + std::to_string(number) +
                               ": not valid JSON (" + e.what() + ")");
    }
    if (!event.is_object() || !event.contains("t") || !event["t"].is_number() ||
        event["t"].get<double>() < 0.0) {
      throw std::runtime_error(file.string() + ":" + std::to_string(number) +
                               ": expected an object with a numeric \"t\" >= 0 (seconds)");
    }
    events.push_back(std::move(event));
  }
  std::stable_sort(events.begin(), events.end(), [](const auto& a, const auto& b) {
    return a["t"].template get<double>() < b["t"].template get<double>();
  });
  return events;
}

namespace {

std::unique_ptr<FrameSource> open_camera(const std::string& spec, const SourceOptions& options) {
  constexpr std::string_view camera_prefix = "camera:";
  const std::string index = spec.rfind(camera_prefix, 0) == 0 ? spec.substr(camera_prefix.size()) : "";
  if (index.empty() || index.find_first_not_of("0123456789") != std::string::npos)
    throw std::runtime_error("--source " + spec + ": expected camera:N with N a camera index");
  return std::make_unique<CameraSource>(std::stoi(index), options.camera_fps);
}

}  // namespace

std::unique_ptr<FrameSource> open_path(const std::string& spec, const SourceOptions& options) {
  const fs::path path(spec);
  if (!fs::exists(path)) throw std::runtime_error(spec + ": no such file or directory");
  if (fs::is_directory(path)) {
    if (find_stream_video(path, "workspace")) return std::make_unique<EpisodeSource>(path);
    return std::make_unique<ImageFolderSource>(path, options.image_folder_fps);
  }
  return std::make_unique<VideoFileSource>(path);
}

void register_media_sources(SourceRegistry& registry) {
  registry.add("camera", open_camera);
  registry.add("pattern", [](const std::string& spec, const SourceOptions&) { return open_pattern(spec); });
}

}  // namespace aura::source
