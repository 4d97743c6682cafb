#include "aura/record/recorder_tap.hpp"

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <spdlog/spdlog.h>

#include "aura/runtime/runtime.hpp"

namespace aura::record {

using nlohmann::json;

RecorderTap::RecorderTap(RecorderOptions options) : recorder_(std::move(options)) {}

RecorderTap::~RecorderTap() {
  stop_.store(true);
  if (wrist_thread_.joinable()) wrist_thread_.join();
  stop_speech_writer();
}

// Writes the queued WAV files until stop_speech_writer(), then whatever is left.
void RecorderTap::write_speech() {
  std::unique_lock lock(speech_mutex_);
  while (true) {
    speech_cv_.wait(lock, [this] { return speech_done_ || !speech_queue_.empty(); });
    if (speech_queue_.empty()) return;
    SpeechFile file = std::move(speech_queue_.front());
    speech_queue_.pop_front();
    lock.unlock();
    std::ofstream out(file.path, std::ios::binary | std::ios::trunc);
    out.write(file.wav->data(), static_cast<std::streamsize>(file.wav->size()));
    out.flush();
    if (!out) spdlog::error("recording: the robot's speech {}: {}", file.path.string(), std::strerror(errno));
    lock.lock();
  }
}

void RecorderTap::stop_speech_writer() {
  {
    std::lock_guard lock(speech_mutex_);
    speech_done_ = true;
  }
  speech_cv_.notify_all();
  if (speech_thread_.joinable()) speech_thread_.join();
}

void RecorderTap::set_source(const source::SourceInfo& info) { recorder_.set_fps(info.fps); }

void RecorderTap::add_wrist_source(std::unique_ptr<source::FrameSource> wrist) {
  wrist_ = std::move(wrist);
  wrist_thread_ = std::thread([this] { read_wrist(); });
}

void RecorderTap::read_wrist() {
  while (!started_.load() && !stop_.load()) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  const auto start = std::chrono::steady_clock::now();
  const double fps = wrist_->info().fps > 0 ? wrist_->info().fps : 30.0;
  const bool live = wrist_->info().live;
  for (std::uint64_t n = 0; !stop_.load(); ++n) {
    std::optional<source::FrameSet> set;
    try {
      set = wrist_->next();
    } catch (const std::exception& e) {
      spdlog::error("recording: the wrist camera {}: {}; wrist.mp4 ends here", wrist_->info().location, e.what());
      return;
    }
    if (!set) return;
    if (!live) std::this_thread::sleep_until(start + std::chrono::duration<double>(static_cast<double>(n) / fps));
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    for (const auto& f : set->frames) recorder_.frame("wrist", f.image, t);
  }
}

void RecorderTap::frames(const source::FrameSet& frames, double t) noexcept {
  started_.store(true);
  try {
    for (const auto& f : frames.frames) recorder_.frame(f.stream, f.image, t);
    for (const auto& e : frames.events) recorder_.source_event(e);
    recorder_.tick(t);
  } catch (const std::exception& e) {
    spdlog::error("recording: {}", e.what());
  }
}

void RecorderTap::row(std::string_view file, const json& row) noexcept {
  try {
    if (file == "decisions.jsonl") {
      json e = row;
      e["type"] = "decision";
      recorder_.session_event(e);
    } else if (file == "evidence.jsonl") {
      evidence(row);
    }
  } catch (const std::exception& e) {
    spdlog::error("recording: a {} row: {}", std::string(file), e.what());
  }
}

void RecorderTap::evidence(const json& row) {
  const auto patch = row.find("patch");
  if (patch == row.end() || !patch->is_object() || !row.contains("t") || !row["t"].is_number()) return;
  const double t = row["t"].get<double>();
  const std::string source = row.value("source", "");
  if (const auto ext = patch->find("extensions"); ext != patch->end() && ext->is_object()) {
    const auto robot = ext->find("robot");
    if (robot != ext->end() && robot->is_object() && robot->contains("joints")) {
      const json& joints = (*robot)["joints"];
      if (joints.is_array() && joints.size() == 6) {
        std::array<double, 6> q{};
        for (std::size_t i = 0; i < 6; ++i) q[i] = joints[i].is_number() ? joints[i].get<double>() : 0.0;
        const json gripper = robot->value("gripper", json(0.0));
        recorder_.robot_state(t, q, gripper.is_number() ? gripper.get<double>() : 0.0);
      }
    }
  }
  const auto events = patch->find("events");
  if (events == patch->end() || !events->is_array() || source == "events") return;  // the source's: events.jsonl
  for (const auto& event : *events) {
    if (!event.is_object()) continue;
    json e = event;
    e["t"] = t;
    e["origin"] = source;
    recorder_.session_event(e);
    const std::string type = event.value("type", "");
    const std::string skill = event.value("skill", "");
    if (source != "runtime" || skill.empty()) continue;
    if (type == "skill_started" || type == "intervention_label_start") recorder_.intervention_start(skill, t);
    else if (type == "intervention_label_end") recorder_.intervention_end(skill, t, "labeled");
    else if (type.rfind("skill_", 0) == 0 && type != "skill_rejected") recorder_.intervention_end(skill, t, type.substr(6));
  }
}

void RecorderTap::speech(const std::string& text, double t, double duration_s,
                         std::shared_ptr<const std::string> wav) noexcept {
  try {
    char name[64];
    std::snprintf(name, sizeof name, "robot_%04llu_t%09.3f.wav", static_cast<unsigned long long>(++speech_count_), t);
    const std::filesystem::path dir = recorder_.dir() / "speech";
    std::filesystem::create_directories(dir);
    recorder_.session_event({{"type", "robot_speech_audio"}, {"t", t}, {"text", text},
                             {"wav", std::string("speech/") + name}, {"duration_s", duration_s}});
    {
      std::lock_guard lock(speech_mutex_);
      speech_queue_.push_back({dir / name, std::move(wav)});
    }
    speech_cv_.notify_one();
    if (!speech_thread_.joinable()) speech_thread_ = std::thread([this] { write_speech(); });
  } catch (const std::exception& e) {
    spdlog::error("recording: the robot's speech \"{}\": {}", text, e.what());
  }
}

void RecorderTap::finished(const runtime::RunResult& result) noexcept {
  stop_.store(true);
  if (wrist_thread_.joinable()) wrist_thread_.join();
  stop_speech_writer();  // every WAV the session names is on disk before the episode closes
  try {
    std::vector<Intervention> interventions;
    if (result.summary.contains("skills")) {
      for (const auto& run : result.summary["skills"]) {
        if (run.value("operator", false)) continue;  // an operator's robot command or teleoperation
        Intervention i{run.value("skill", ""), run.value("start", 0.0), run.value("end", 0.0),
                       run.value("parameters", json::object())};
        if (i.end > i.start) interventions.push_back(std::move(i));
      }
    }
    // The teleoperator's labeled interventions (docs/teleop.md), after the skill runs.
    if (const json* labeled = result.summary.contains("teleop") ? &result.summary["teleop"] : nullptr;
        labeled && labeled->contains("interventions")) {
      for (const auto& label : (*labeled)["interventions"]) {
        Intervention i{label.value("skill", ""), label.value("start", 0.0), label.value("end", 0.0), json::object()};
        if (i.end > i.start) interventions.push_back(std::move(i));
      }
    }
    recorder_.finish(std::move(interventions), result.ground_truth);
  } catch (const std::exception& e) {
    spdlog::error("recording: {}", e.what());
  }
}

}  // namespace aura::record
