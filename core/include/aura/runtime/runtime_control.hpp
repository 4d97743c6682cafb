// aura/runtime/runtime_control.hpp -- commands from outside the cycle (REST API, stdin).
//
// Any thread may queue a command; the cycle takes the queue at the start of its next
// cycle, in arrival order, and fulfils each command's future with the outcome. A stop does
// not queue: stop_now() reaches the executor (and so the backend) at once, whatever the
// cycle is doing, and the cycle records it when it next commits. Manual
// skill triggers take the same path as the engine's EXECUTE_ACTION, after the same checks:
// the skill must exist, the task's safety rules must not hold, the robot must be idle, and
// the engine's gates must pass (preconditions, no repetition, trigger steps, human
// priority) unless the request is forced with a reason.
// THREAD: every member is safe from any thread.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <future>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>

#include "aura/runtime/robot_command.hpp"
#include "aura/world/frame_buffer.hpp"

namespace aura::runtime {

struct CommandResult {
  bool ok = false;
  std::string code;     // "ok", "unknown_skill", "robot_busy", "safety", "unknown_monitor", ...
  std::string message;  // for people
  nlohmann::json detail = nullptr;  // an object merged into the API's answer (a robot command's run, pose, ...)
};

struct ExecuteSkill {
  ExecuteSkill() = default;
  ExecuteSkill(std::string skill_id, nlohmann::json skill_parameters = nlohmann::json::object(), bool forced = false,
               std::string why = {})
      : skill(std::move(skill_id)), parameters(std::move(skill_parameters)), force(forced), reason(std::move(why)) {}
  std::string skill;
  nlohmann::json parameters = nlohmann::json::object();
  // Skips the engine's gates (never the safety rules or a busy robot); `reason` (non-empty)
  // is logged and recorded in the decision.
  bool force = false;
  std::string reason;
};
struct StopRobot {};
// Typed text (POST /api/utterance: source "api" unless the client names one; aura-host
// --stdin: "stdin"), the event's "channel". With a monitor declaring "typed_input" on (the
// sound monitor), it is interpreted like speech; see runtime.cpp.
struct Utterance {
  std::string text;
  std::string source = "typed";
};
struct SetMonitorEnabled {
  std::string monitor;
  bool enabled = true;
};

// The operator's recovery of the robot from a protective stop (POST /api/robot/recover,
// "/recover" on aura-host --stdin). Refused while a safety rule holds or a skill runs;
// otherwise every skill executor that offers maintenance (ABI 1.3) is asked to
// clear_protective_stop. The outcome is a world event (robot_recovered or
// robot_recovery_refused), and the run the stop interrupted no longer counts against the
// skill's attempts, so the engine may dispatch it again (see docs/runtime.md).
struct RecoverRobot {};

// A line the robot said (SPEAK, ASK_HUMAN), kept for GET /api/speech: its text, its kind
// ("speech" | "question"), the decision's time, and its audio as a WAV file (mono S16).
struct SpeechClip {
  std::uint64_t id = 0;  // 1, 2, ... in the order said (publish_speech numbers them)
  std::string text, kind;
  double t = 0.0, duration_s = 0.0;
  std::shared_ptr<const std::string> wav;
};

// Teleoperation (docs/teleop.md): the operator takes the arm as a run of the robot's
// executor (start: refused while a skill runs unless cancel_running, while a safety rule or
// hold says no motion, and while a stop is latched), gives it back (end), and labels what
// they do: label_start with a task skill opens a labeled intervention, label_end closes it.
// label_toggle (a device button) ends the open label, else starts the last label's skill.
// Labels are the ground truth a recording's annotations.json holds; they need no teleop.
struct Teleop {
  enum class Kind { start, end, label_start, label_end, label_toggle };
  Kind kind = Kind::start;
  std::string skill;            // label_start: the task skill of the intervention
  bool cancel_running = false;  // start: cancel a running skill first
  std::string origin = "api";   // "api", "stdin", "spacemouse", "mqtt"
};

// One reading of a teleoperation device, sent with RuntimeControl::teleop_input from the
// device's thread: the twist of the flange, the deadman (held = true), and a gripper
// closure when a button asks for one.
struct TeleopMotion {
  std::array<double, 6> twist{};  // vx vy vz (m/s), wx wy wz (rad/s), robot base frame
  bool deadman = false;
  std::optional<double> gripper;  // 0 open .. 1 closed
};

using Command = std::variant<ExecuteSkill, StopRobot, Utterance, SetMonitorEnabled, RecoverRobot, RobotCommand, Teleop>;

class RuntimeControl {
 public:
  std::future<CommandResult> submit(Command command) {
    std::promise<CommandResult> promise;
    auto future = promise.get_future();
    std::lock_guard lock(mutex_);
    queue_.push_back({std::move(command), std::move(promise)});
    return future;
  }

  struct Pending {
    Command command;
    std::promise<CommandResult> promise;
  };

  std::vector<Pending> take() {
    std::lock_guard lock(mutex_);
    std::vector<Pending> out;
    out.swap(queue_);
    return out;
  }

  // Stops the running skill now (see EmergencyStop); `origin` "operator", "stdin", ...
  // Before a runtime installed its handler, or after the run: code "stopped".
  CommandResult stop_now(const std::string& origin, const std::string& reason) {
    std::function<CommandResult(const std::string&, const std::string&)> handler;
    {
      std::lock_guard lock(mutex_);
      handler = stop_handler_;
    }
    if (!handler) return {false, "stopped", "no run is in progress"};
    return handler(origin, reason);
  }
  // The runtime's stop path; an empty function removes it.
  void set_stop_handler(std::function<CommandResult(const std::string&, const std::string&)> handler) {
    std::lock_guard lock(mutex_);
    stop_handler_ = std::move(handler);
  }

  // A teleoperation input goes to the executor from the calling thread, not through the
  // cycle (a released deadman stops the arm before this returns). Refused with code
  // "not_teleop" while no teleoperation runs; "stopped" before a runtime installed its
  // handler or after the run.
  CommandResult teleop_input(const TeleopMotion& motion) {
    std::function<CommandResult(const TeleopMotion&)> handler;
    {
      std::lock_guard lock(mutex_);
      handler = teleop_handler_;
    }
    if (!handler) return {false, "stopped", "no run is in progress"};
    return handler(motion);
  }
  void set_teleop_handler(std::function<CommandResult(const TeleopMotion&)> handler) {
    std::lock_guard lock(mutex_);
    teleop_handler_ = std::move(handler);
  }

  // The runtime's status (monitors, robot, recent decisions), republished every cycle.
  std::shared_ptr<const nlohmann::json> status() const {
    std::lock_guard lock(mutex_);
    return status_;
  }
  void publish_status(nlohmann::json status) {
    auto shared = std::make_shared<const nlohmann::json>(std::move(status));
    std::lock_guard lock(mutex_);
    status_ = std::move(shared);
  }

  // The newest workspace frame as the cycle saw it (payload: std::shared_ptr<const
  // cv::Mat>, BGR8), republished every cycle; nullopt before the first frame.
  std::optional<world::Frame> latest_frame() const {
    std::lock_guard lock(frame_mutex_);
    return frame_;
  }
  void publish_frame(world::Frame frame) {
    std::lock_guard lock(frame_mutex_);
    frame_ = std::move(frame);
  }

  // The robot's last kMaxSpeechClips lines, oldest first, and how many it said in all.
  static constexpr std::size_t kMaxSpeechClips = 32;
  void publish_speech(SpeechClip clip) {
    std::lock_guard lock(speech_mutex_);
    clip.id = ++speech_total_;
    speech_.push_back(std::move(clip));
    if (speech_.size() > kMaxSpeechClips) speech_.erase(speech_.begin());
  }
  std::vector<SpeechClip> speech() const {
    std::lock_guard lock(speech_mutex_);
    return speech_;
  }
  std::uint64_t speech_total() const {
    std::lock_guard lock(speech_mutex_);
    return speech_total_;
  }

 private:
  mutable std::mutex mutex_;
  std::vector<Pending> queue_;
  std::function<CommandResult(const std::string&, const std::string&)> stop_handler_;
  std::function<CommandResult(const TeleopMotion&)> teleop_handler_;
  std::shared_ptr<const nlohmann::json> status_ = std::make_shared<const nlohmann::json>(nlohmann::json::object());
  mutable std::mutex frame_mutex_;
  std::optional<world::Frame> frame_;
  mutable std::mutex speech_mutex_;
  std::vector<SpeechClip> speech_;
  std::uint64_t speech_total_ = 0;
};

}  // namespace aura::runtime
