#include "aura/record/recorder.hpp"

#include <fcntl.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <stdexcept>

#include <spdlog/spdlog.h>

#include "aura/action/kinematics.hpp"

namespace aura::record {

namespace fs = std::filesystem;
using nlohmann::json;

Recorder::Recorder(RecorderOptions options) : options_(std::move(options)) {
  std::error_code ec;
  fs::create_directories(options_.dir, ec);
  if (ec || !fs::is_directory(options_.dir))
    throw std::runtime_error("--record " + options_.dir.string() + ": cannot create the episode folder" +
                             (ec ? ": " + ec.message() : ""));
  events_ = open_jsonl("events.jsonl");
  session_ = open_jsonl("session.jsonl");
  signals_ = std::make_unique<SignalFile>(options_.dir / "signals.h5");
  robot_t_ = signals_->add("/robot/t", 1, "s", "time of each robot state sample (media time of the run)");
  robot_q_ = signals_->add("/robot/joint_positions", 6, "rad", "UR5 joints base, shoulder, elbow, wrist 1-3");
  robot_qd_ = signals_->add("/robot/joint_velocities", 6, "rad/s", "difference of successive joint positions");
  robot_tcp_ = signals_->add("/robot/tcp_pose", 7, "m, quaternion",
                             "flange in the robot base frame: x, y, z, qw, qx, qy, qz (UR5 forward kinematics)");
  robot_gripper_ = signals_->add("/robot/gripper", 1, "1", "gripper command/position, 0 open .. 1 closed");
  signals_->flush();
  next_flush_ = std::chrono::steady_clock::now() + options_.flush_period;
  session_event({{"t", 0.0}, {"type", "recording_started"}, {"control_mode", "autonomous"}, {"source", options_.source}});
}

Recorder::~Recorder() {
  if (!finished_) finish();
  for (JsonlFile* f : {&events_, &session_})
    if (f->fd >= 0) ::close(f->fd);
}

Recorder::JsonlFile Recorder::open_jsonl(const std::string& name) {
  JsonlFile file;
  file.path = options_.dir / name;
  file.fd = ::open(file.path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (file.fd < 0) throw std::runtime_error(file.path.string() + ": cannot create: " + std::strerror(errno));
  return file;
}

void Recorder::fail(const std::string& message) {
  std::vector<Stream*> streams;
  {
    std::lock_guard lock(mutex_);
    if (error_) return;
    error_ = message;
    for (auto& [name, s] : streams_) streams.push_back(&s);
  }
  spdlog::error("recording to {} stopped: {}; the run goes on without it", options_.dir.string(), message);
  for (Stream* s : streams) s->track->abort();
}

bool Recorder::failed() const {
  std::lock_guard lock(mutex_);
  return error_.has_value();
}

std::optional<std::string> Recorder::error() const {
  std::lock_guard lock(mutex_);
  return error_;
}

void Recorder::set_fps(double fps) {
  if (fps > 0.0 && fps < 1000.0) options_.fps = fps;
}

Recorder::Stream* Recorder::stream(const std::string& name) {
  auto it = streams_.find(name);
  if (it != streams_.end()) return &it->second;
  VideoTrackOptions video;
  video.file = options_.dir / (name + ".mp4");
  video.fps = options_.fps;
  video.queue_frames = options_.queue_frames;
  video.block_when_full = options_.block_when_full;
  Stream s;
  s.track = std::make_unique<VideoTrack>(std::move(video));
  return &streams_.emplace(name, std::move(s)).first->second;
}

void Recorder::frame(const std::string& stream_name, const cv::Mat& image, double t) {
  VideoTrack* track = nullptr;
  {
    std::lock_guard lock(mutex_);
    if (error_ || finished_) return;
    Stream* s = stream(stream_name);
    ++s->pushed;
    track = s->track.get();
  }
  track->push(image, t);  // may wait (block_when_full) outside the lock
}

void Recorder::write_line(JsonlFile& file, const json& value) {
  if (failed() || finished_ || file.fd < 0) return;
  std::string text = value.dump(-1, ' ', false, json::error_handler_t::replace);
  text += '\n';
  const char* p = text.data();
  std::size_t left = text.size();
  while (left > 0) {
    const ssize_t n = ::write(file.fd, p, left);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      fail(file.path.string() + ": write failed: " + std::strerror(n < 0 ? errno : ENOSPC));
      return;
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  ++file.lines;
}

void Recorder::source_event(const json& event) {
  write_line(events_, event);
  if (event.contains("t") && event["t"].is_number()) last_t_ = std::max(last_t_, event["t"].get<double>());
}

void Recorder::session_event(const json& event) { write_line(session_, event); }

void Recorder::robot_state(double t, const std::array<double, 6>& q, double gripper) {
  if (failed() || finished_) return;
  std::array<double, 6> qd{};
  if (last_q_ && t > last_q_->first)
    for (std::size_t i = 0; i < 6; ++i) qd[i] = (q[i] - last_q_->second[i]) / (t - last_q_->first);
  else if (last_q_ && t <= last_q_->first)
    return;  // one sample per instant: a repeated report adds nothing
  last_q_ = {t, q};
  action::Joints joints;
  for (int i = 0; i < 6; ++i) joints[i] = q[static_cast<std::size_t>(i)];
  const action::Pose pose = action::to_pose(action::ur5::forward(joints));
  const double tcp[7] = {pose.position.x(),    pose.position.y(),    pose.position.z(),   pose.orientation.w(),
                         pose.orientation.x(), pose.orientation.y(), pose.orientation.z()};
  signals_->append(robot_t_, t);
  signals_->append(robot_q_, q.data());
  signals_->append(robot_qd_, qd.data());
  signals_->append(robot_tcp_, tcp);
  signals_->append(robot_gripper_, gripper);
  last_t_ = std::max(last_t_, t);
}

void Recorder::intervention_start(const std::string& skill, double t) {
  open_interventions_[skill] = t;
  session_event({{"t", t}, {"type", "intervention_start"}, {"skill", skill}, {"label", skill}});
}

void Recorder::intervention_end(const std::string& skill, double t, const std::string& state) {
  session_event({{"t", t}, {"type", "intervention_end"}, {"skill", skill}, {"label", skill}, {"state", state}});
  const auto it = open_interventions_.find(skill);
  if (it == open_interventions_.end()) return;
  if (t > it->second) interventions_.push_back({skill, it->second, t, json::object()});
  open_interventions_.erase(it);
  annotations_dirty_ = true;
}

void Recorder::flush_signals() {
  std::vector<std::pair<Stream*, std::vector<double>>> times;
  {
    std::lock_guard lock(mutex_);
    for (auto& [name, s] : streams_) {
      if (s.timestamps < 0)
        s.timestamps = signals_->add("/video/" + name + "/t", 1, "s", "media time of each frame of " + name + ".mp4");
      times.emplace_back(&s, s.track->take_timestamps());
    }
  }
  for (auto& [s, ts] : times)
    for (double t : ts) signals_->append(s->timestamps, t);
  signals_->flush();
}

void Recorder::check_disk() {
  struct statvfs fs_info {};
  if (::statvfs(options_.dir.c_str(), &fs_info) != 0) return;
  const std::uint64_t free_bytes = static_cast<std::uint64_t>(fs_info.f_bavail) * fs_info.f_frsize;
  if (free_bytes < options_.min_free_bytes)
    fail("the disk is full: " + std::to_string(free_bytes >> 10) + " KiB free on " + options_.dir.string() +
         ", below the " + std::to_string(options_.min_free_bytes >> 20) + " MiB the recorder keeps free");
}

void Recorder::tick(double t) {
  last_t_ = std::max(last_t_, t);
  if (failed() || finished_) return;
  std::optional<std::string> track_error;
  {
    std::lock_guard lock(mutex_);
    for (auto& [name, s] : streams_)
      if (!track_error) track_error = s.track->error();
  }
  if (track_error) return fail(*track_error);
  const auto now = std::chrono::steady_clock::now();
  if (now < next_flush_) return;
  next_flush_ = now + options_.flush_period;
  try {
    check_disk();
    if (failed()) return;
    flush_signals();
    for (JsonlFile* f : {&events_, &session_}) ::fdatasync(f->fd);
    if (annotations_dirty_) {
      write_json("annotations.json", annotations(std::nullopt));
      annotations_dirty_ = false;
    }
    write_json("summary.json", summary());
  } catch (const std::exception& e) {
    fail(e.what());
  }
}

void Recorder::write_json(const std::string& name, const json& value) {
  const fs::path file = options_.dir / name;
  const fs::path tmp = options_.dir / (name + ".tmp");
  {
    errno = 0;
    std::ofstream out(tmp, std::ios::trunc);
    out << value.dump(2) << '\n';
    out.flush();
    if (!out) {
      // The stream keeps no cause; the failed open or write left it in errno.
      throw std::runtime_error(tmp.string() + ": write failed" +
                               (errno != 0 ? std::string(": ") + std::strerror(errno) : std::string()));
    }
  }
  std::error_code ec;
  fs::rename(tmp, file, ec);
  if (ec) throw std::runtime_error(file.string() + ": cannot replace: " + ec.message());
}

json Recorder::annotations(const std::optional<json>& ground_truth) const {
  const double frame = options_.fps > 0 ? 1.0 / options_.fps : 0.0;
  const double duration = std::max(last_t_ + frame, 1e-3);
  json list = json::array();
  for (const auto& i : interventions_) {
    const double start = std::clamp(i.start, 0.0, duration), end = std::clamp(i.end, 0.0, duration);
    if (end <= start) continue;
    json e = {{"skill", i.skill}, {"start", start}, {"end", end}};
    if (i.parameters.is_object() && !i.parameters.empty()) e["parameters"] = i.parameters;
    list.push_back(std::move(e));
  }
  json doc = {{"duration", duration}, {"interventions", std::move(list)}, {"source", "recording"},
              {"recorded_from", options_.source}};
  if (ground_truth && ground_truth->is_object()) {
    for (const char* key : {"steps", "state_keyframes"})
      if (ground_truth->contains(key)) doc[key] = (*ground_truth)[key];
  }
  return doc;
}

json Recorder::summary() const {
  json streams = json::object();
  {
    std::lock_guard lock(mutex_);
    for (const auto& [name, s] : streams_)
      streams[name] = {{"file", name + ".mp4"}, {"frames_given", s.pushed}, {"frames_written", s.track->written()},
                       {"frames_dropped", s.track->dropped()}};
  }
  std::uint64_t dropped = 0;
  for (const auto& [name, s] : streams.items()) dropped += s["frames_dropped"].get<std::uint64_t>();
  const auto err = error();
  return {{"recording", true},
          {"source", options_.source},
          {"fps", options_.fps},
          {"final", finished_},
          {"streams", streams},
          {"frames_dropped", dropped},
          {"robot_samples", signals_ ? signals_->rows(robot_t_) : 0},
          {"source_events", events_.lines},
          {"session_events", session_.lines},
          {"interventions", interventions_.size()},
          {"duration_s", last_t_},
          {"error", err ? json(*err) : json(nullptr)}};
}

void Recorder::finish(std::optional<std::vector<Intervention>> interventions, const std::optional<json>& ground_truth) {
  if (finished_) return;
  std::vector<Stream*> streams;
  {
    std::lock_guard lock(mutex_);
    for (auto& [name, s] : streams_) streams.push_back(&s);
  }
  for (Stream* s : streams) s->track->close();  // drains and writes each MP4's index
  if (interventions) {
    interventions_ = std::move(*interventions);
    open_interventions_.clear();
  }
  if (!failed()) {
    try {
      for (Stream* s : streams)
        if (auto e = s->track->error()) throw std::runtime_error(*e);
      flush_signals();
      signals_->close();
      write_json("annotations.json", annotations(ground_truth));
    } catch (const std::exception& e) {
      fail(e.what());
    }
  }
  finished_ = true;
  try {
    write_json("summary.json", summary());
  } catch (const std::exception& e) {
    spdlog::error("recording: {}", e.what());
  }
  for (JsonlFile* f : {&events_, &session_})
    if (f->fd >= 0) ::fdatasync(f->fd);
}

}  // namespace aura::record
