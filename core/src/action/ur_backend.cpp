// UrBackend (aura/action/ur_backend.hpp): commands become URScript programs sent through
// the I/O thread (ur_io.hpp); sync() reads its samples and events and settles motions.
#include "aura/action/ur_backend.hpp"
#include "aura/action/motion_bounds.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <functional>
#include <limits>
#include <mutex>
#include <optional>
#include <thread>
#include <utility>

#include "aura/action/robotiq.hpp"
#include "aura/action/rtde.hpp"
#include "ur_io.hpp"

namespace aura::action {

namespace {

using Clock = std::chrono::steady_clock;

constexpr int kRuntimeStopped = 1, kRuntimePlaying = 2;

urscript::Watchdog watchdog_of(const UrConfig& c) {
  return {c.heartbeat_register, c.heartbeat_timeout_s, c.stop_deceleration};
}

const char* safety_name(int mode) {
  static const char* names[] = {"?",          "NORMAL",         "REDUCED",
                                "PROTECTIVE_STOP", "RECOVERY",   "SAFEGUARD_STOP",
                                "SYSTEM_EMERGENCY_STOP", "ROBOT_EMERGENCY_STOP", "VIOLATION",
                                "FAULT",      "VALIDATE_JOINT_ID", "UNDEFINED_SAFETY_MODE",
                                "AUTOMATIC_MODE_SAFEGUARD_STOP", "SYSTEM_THREE_POSITION_ENABLING_STOP"};
  return mode >= 1 && mode <= 13 ? names[mode] : "UNKNOWN";
}
bool safety_ok(int mode) { return mode == 1 || mode == 2; }

constexpr int kRobotModeRunning = 7;
const char* robot_mode_name(int mode) {
  static const char* names[] = {"NO_CONTROLLER", "DISCONNECTED", "CONFIRM_SAFETY", "BOOTING", "POWER_OFF",
                                "POWER_ON",      "IDLE",         "BACKDRIVE",      "RUNNING", "UPDATING_FIRMWARE"};
  return mode >= -1 && mode <= 8 ? names[mode + 1] : "UNKNOWN";
}


}  // namespace

// ---- the backend ------------------------------------------------------------------------

struct UrBackend::Motion {
  CommandId id = 0;
  bool linear = false;
  bool velocity = false;          // speed_joints: q is the joint velocity
  Joints q = Joints::Zero();
  Pose pose;
  std::string script;
  std::uint64_t sent_after = 0;  // sample sequence when the script was sent
  bool held = false;
  bool seen_playing = false;
};

UrBackend::UrBackend(UrConfig config, std::int64_t start_time_ns) : config_(std::move(config)) {
  if (!(config_.rtde_frequency > 0 && config_.rtde_frequency <= 500))
    throw std::invalid_argument("ur: rtde_frequency must be in (0, 500] Hz");
  if (!(config_.heartbeat_register >= 0 && config_.heartbeat_register <= 47))
    throw std::invalid_argument("ur: heartbeat_register must be in 0..47 (input_int_register_N), found " +
                                std::to_string(config_.heartbeat_register));
  const double min_timeout = 5.0 / config_.rtde_frequency;
  if (!(config_.heartbeat_timeout_s >= min_timeout && config_.heartbeat_timeout_s <= 2.0))
    throw std::invalid_argument("ur: heartbeat_timeout_s must be in [" + urscript::number(min_timeout) +
                                ", 2] s (at least 5 control periods at rtde_frequency " +
                                urscript::number(config_.rtde_frequency) + " Hz), found " +
                                (std::isfinite(config_.heartbeat_timeout_s) ? urscript::number(config_.heartbeat_timeout_s)
                                                                            : std::string("a non-finite number")));
  if (!(config_.speedj_hold_s > 0.0 && config_.speedj_hold_s <= 1.0))
    throw std::invalid_argument("ur: speedj_hold_s must be in (0, 1] s, found " +
                                (std::isfinite(config_.speedj_hold_s) ? urscript::number(config_.speedj_hold_s)
                                                                      : std::string("a non-finite number")));
  // The limits every movej / movel and stopj is sent with (motion_bounds.hpp).
  const auto& l = config_.limits;
  JointLimits joints = JointLimits::ur5();
  joints.max_velocity.setConstant(l.joint_velocity);
  joints.max_acceleration.setConstant(l.joint_acceleration);
  std::string problem = motion_limits_problem(joints, l.linear_velocity, l.linear_acceleration);
  if (problem.empty()) problem = stop_deceleration_problem(config_.stop_deceleration);
  if (!problem.empty()) throw std::invalid_argument("ur: " + problem);
  state_.time_ns = start_time_ns;
  state_.available = false;
  io_ = std::make_unique<Io>(config_);
}

UrBackend::~UrBackend() = default;

std::int64_t UrBackend::control_period_ns() const {
  return static_cast<std::int64_t>(std::llround(1e9 / config_.rtde_frequency));
}

CommandId UrBackend::fail(CommandId id, std::string why) {
  state_.failed = id;
  state_.fault = std::move(why);
  state_.completed = std::max(state_.completed, id);
  return id;
}

std::vector<BackendEvent> UrBackend::take_events() { return std::exchange(events_, {}); }

UrSample UrBackend::last_sample() const {
  std::lock_guard lock(io_->m);
  return io_->sample;
}

bool UrBackend::check_available(CommandId id) {
  std::string why;
  {
    std::lock_guard lock(io_->m);
    if (!io_->connected || !io_->have_sample) why = "robot unavailable: " + io_->lost_reason;
    else if (!safety_ok(io_->sample.safety_mode))
      why = std::string("robot in safety mode ") + safety_name(io_->sample.safety_mode) +
            " (an operator must clear it on the pendant or through the dashboard)";
    else if (io_->sample.robot_mode != kRobotModeRunning)
      why = std::string("the arm is not ready (robot mode ") + robot_mode_name(io_->sample.robot_mode) +
            "): power it on and release the brakes";
  }
  if (why.empty()) return true;
  fail(id, why);
  return false;
}

void UrBackend::send_motion() {
  std::lock_guard lock(io_->m);
  motion_->sent_after = io_->sample.sequence;
  motion_->seen_playing = false;
  if (!io_->send_script(motion_->script)) {
    const CommandId id = motion_->id;
    motion_.reset();
    state_.moving = false;
    fail(id, "could not send the URScript to the secondary interface");
  }
}

CommandId UrBackend::move_joints(const Joints& target, double speed) {
  const CommandId id = next_id_++;
  if (motion_) return fail(id, "a motion is already running");
  if (!(speed > 0.0 && speed <= 1.0)) return fail(id, "speed outside (0, 1]");
  if (!check_available(id)) return id;
  motion_ = std::make_unique<Motion>();
  motion_->id = id;
  motion_->q = target;
  motion_->script = urscript::movej("aura_move_" + std::to_string(id), target, speed, config_.limits, watchdog_of(config_));
  state_.moving = true;
  state_.paused = false;
  send_motion();
  return id;
}

CommandId UrBackend::move_linear(const Pose& target, double speed) {
  const CommandId id = next_id_++;
  if (motion_) return fail(id, "a motion is already running");
  if (!(speed > 0.0 && speed <= 1.0)) return fail(id, "speed outside (0, 1]");
  if (!check_available(id)) return id;
  motion_ = std::make_unique<Motion>();
  motion_->id = id;
  motion_->linear = true;
  motion_->pose = target;
  motion_->script = urscript::movel("aura_move_" + std::to_string(id), target, speed, config_.limits, watchdog_of(config_));
  state_.moving = true;
  state_.paused = false;
  send_motion();
  return id;
}

CommandId UrBackend::speed_joints(const Joints& velocity, double acceleration) {
  const CommandId id = next_id_++;
  if (motion_ && !motion_->velocity) return fail(id, "speed_joints: a move_* motion is running");
  const auto& l = config_.limits;
  for (int i = 0; i < 6; ++i)
    if (!(std::abs(velocity[i]) <= l.joint_velocity * (1.0 + 1e-9)))
      return fail(id, "speed_joints: joint " + std::to_string(i + 1) + " velocity " +
                          (std::isfinite(velocity[i]) ? urscript::number(velocity[i]) : std::string("(not finite)")) +
                          " rad/s exceeds the limit " + urscript::number(l.joint_velocity) + " rad/s");
  if (!(acceleration > 0.0 && acceleration <= l.joint_acceleration * (1.0 + 1e-9)))
    return fail(id, "speed_joints: acceleration outside (0, " + urscript::number(l.joint_acceleration) + "] rad/s^2");
  if (!check_available(id)) return id;
  const bool zero = velocity.isZero(0.0);
  bool held = false;
  if (motion_) {  // replaces the running velocity command, which ends here
    state_.completed = std::max(state_.completed, motion_->id);
    held = motion_->held && !zero;  // a zero velocity is the brake a held command is under anyway
  } else {
    state_.paused = false;
  }
  const std::string name = "aura_speed_" + std::to_string(id);
  motion_ = std::make_unique<Motion>();
  motion_->id = id;
  motion_->velocity = true;
  motion_->q = velocity;
  motion_->held = held;
  motion_->script = zero ? urscript::stopj(name, acceleration)
                         : urscript::speedj(name, velocity, acceleration, config_.speedj_hold_s, watchdog_of(config_));
  state_.moving = true;
  if (!held) send_motion();
  return id;
}

CommandId UrBackend::set_gripper(double position) {
  const CommandId id = next_id_++;
  if (!(position >= 0.0 && position <= 1.0)) return fail(id, "gripper position outside [0, 1]");
  if (!config_.gripper) return fail(id, "no gripper configured (\"gripper\": false)");
  if (!check_available(id)) return id;
  if (gripper_command_ != 0) state_.completed = std::max(state_.completed, gripper_command_);
  const std::uint8_t target = robotiq::position_byte(position);
  std::lock_guard lock(io_->m);
  if (!io_->gripper_active) return fail(id, "the gripper is not activated yet");
  if (!io_->send_line(io_->grip, robotiq::go_to(target, config_.gripper_speed, config_.gripper_force),
                      [](const std::optional<std::string>&) {}))
    return fail(id, "could not send to the gripper socket");
  gripper_command_ = id;
  gripper_target_ = target;
  gripper_after_ = io_->gripper_seq;
  state_.gripper_moving = true;
  return id;
}

CommandId UrBackend::set_compliant(bool on) {
  const CommandId id = next_id_++;
  if (on == state_.compliant) {
    state_.completed = std::max(state_.completed, id);
    return id;
  }
  if (on && !check_available(id)) return id;
  {
    std::lock_guard lock(io_->m);
    const std::string name = "aura_force_" + std::to_string(id);
    const bool sent = io_->send_script(on ? urscript::force_mode(name, config_.force, watchdog_of(config_))
                                          : urscript::end_force_mode(name));
    if (!sent && on) return fail(id, "could not send the URScript to the secondary interface");
  }
  state_.compliant = on;
  state_.completed = std::max(state_.completed, id);
  return id;
}

void UrBackend::pause() {
  state_.paused = true;
  if (!motion_ || motion_->held) return;
  motion_->held = true;
  std::lock_guard lock(io_->m);
  io_->send_script(urscript::stopj("aura_pause", config_.stop_deceleration));
}

void UrBackend::resume() {
  state_.paused = false;
  if (!motion_ || !motion_->held) return;
  motion_->held = false;
  send_motion();
}

void UrBackend::stop() {
  CommandId last = 0;
  {
    std::lock_guard lock(io_->m);
    io_->send_script(urscript::stopj("aura_stop", config_.stop_deceleration));
    io_->send_line(io_->dash, "stop\n", [](const std::optional<std::string>&) {});
    if (gripper_command_) io_->send_line(io_->grip, "SET GTO 0\n", [](const std::optional<std::string>&) {});
  }
  if (motion_) last = std::max(last, motion_->id);
  if (gripper_command_) last = std::max(last, gripper_command_);
  motion_.reset();
  gripper_command_ = 0;
  state_.moving = state_.gripper_moving = state_.paused = false;
  state_.compliant = false;
  if (last) fail(last, "stopped");
}

void UrBackend::set_speed_fraction(double fraction) {
  if (!config_.speed_slider)
    throw std::logic_error("ur: set_speed_fraction needs \"speed_slider\": true (the host must own the RTDE speed slider)");
  if (!(fraction > 0.0 && fraction <= 1.0))
    throw std::invalid_argument("ur: speed fraction " + urscript::number(fraction) + " outside (0, 1]");
  std::lock_guard lock(io_->m);
  io_->speed_fraction = fraction;
}

std::string UrBackend::dashboard(const std::string& command) {
  std::unique_lock lock(io_->m);
  if (io_->dash.fd < 0) throw std::runtime_error("ur: dashboard: not connected (" + io_->lost_reason + ")");
  auto reply = io_->request(io_->dash, command, lock);
  if (!reply) throw std::runtime_error("ur: dashboard: no reply to '" + command + "'");
  return *reply;
}

std::string ur_safety_mode_name(int mode) { return safety_name(mode); }
std::string ur_robot_mode_name(int mode) { return robot_mode_name(mode); }

// Polls the I/O thread's newest sample (it keeps streaming while the owner waits here) until
// one newer than the call satisfies `done`; returns the last sample seen either way.
UrSample UrBackend::wait_for_sample(const std::function<bool(const UrSample&)>& done, double wait_s) {
  const auto end = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(wait_s));
  const std::uint64_t after = last_sample().sequence;
  UrSample s = last_sample();
  while (!(s.sequence > after && done(s)) && Clock::now() < end) {
    std::this_thread::sleep_for(std::chrono::nanoseconds(control_period_ns()));
    s = last_sample();
  }
  return s;
}

UrRecovery UrBackend::clear_protective_stop(double wait_s) {
  UrRecovery out;
  const auto refuse = [&](const std::string& why, bool retry_later) {
    throw UrRecoveryRefused(why, retry_later, out.done);
  };
  const auto send = [&](const std::string& command) {
    std::string reply;
    try {
      reply = dashboard(command);
    } catch (const std::runtime_error& e) {
      refuse(e.what(), false);
    }
    out.done.push_back(command + ": " + reply);
    return reply;
  };
  {
    std::lock_guard lock(io_->m);
    if (!io_->connected || !io_->have_sample) refuse("the controller is not connected (" + io_->lost_reason + ")", false);
  }
  UrSample s = last_sample();
  const int safety = s.safety_mode;
  const std::string safety_text = safety_name(safety);
  if (safety == 6 || safety == 7)
    refuse("the controller is in " + safety_text +
               ": an emergency stop cannot be cleared remotely; release the emergency stop button, then confirm "
               "on the pendant",
           false);
  if (safety == 5 || safety == 12 || safety == 13)
    refuse("the controller is in " + safety_text + ": a safeguard stop ends when its safeguard input is reset, not remotely",
           false);
  if (safety == 3) {
    send("close safety popup");
    const std::string reply = send("unlock protective stop");
    if (reply.rfind("Protective stop releasing", 0) != 0)
      refuse("the controller refused to unlock the protective stop: " + reply, true);
    s = wait_for_sample([](const UrSample& x) { return safety_ok(x.safety_mode); }, wait_s);
    if (!safety_ok(s.safety_mode))
      refuse("the controller still reports " + std::string(safety_name(s.safety_mode)) + " " + std::to_string(wait_s) +
                 " s after the unlock",
             true);
    out.cleared = true;
  } else if (!safety_ok(safety)) {
    refuse("the controller is in " + safety_text +
               ": it is not a protective stop, so it cannot be cleared from here; see the pendant (a violation or "
               "fault needs its safety system restarted there)",
           false);
  }
  if (s.robot_mode == 3) {  // POWER_OFF
    send("power on");
    s = wait_for_sample([](const UrSample& x) { return x.robot_mode == 5; }, wait_s);  // IDLE: powered, brakes on
    out.cleared = true;
  }
  if (s.robot_mode == 5) {  // IDLE
    send("brake release");
    s = wait_for_sample([](const UrSample& x) { return x.robot_mode == kRobotModeRunning; }, wait_s);
    out.cleared = true;
  }
  out.safety_mode = safety_name(s.safety_mode);
  out.robot_mode = robot_mode_name(s.robot_mode);
  if (s.robot_mode != kRobotModeRunning)
    refuse("the arm is not ready: robot mode " + out.robot_mode + " (power it on and release the brakes on the pendant)",
           false);
  return out;
}

void UrBackend::check_motion(const UrSample& s) {
  Motion& m = *motion_;
  if (m.held || s.sequence <= m.sent_after) return;
  if (s.runtime_state == kRuntimePlaying) m.seen_playing = true;
  const bool still = s.qd.cwiseAbs().maxCoeff() < config_.still_velocity;
  bool at = false;
  if (m.velocity) {
    at = m.q.isZero(0.0);  // a zero velocity is done at rest
  } else if (m.linear) {
    const Pose actual = urscript::from_ur_pose(s.tcp);
    at = (actual.position - m.pose.position).norm() <= config_.position_tolerance &&
         actual.orientation.angularDistance(m.pose.orientation) <= config_.orientation_tolerance;
  } else {
    at = (s.q - m.q).cwiseAbs().maxCoeff() <= config_.joint_tolerance;
  }
  if (at && still) {
    state_.completed = std::max(state_.completed, m.id);
    motion_.reset();
    state_.moving = false;
    return;
  }
  const auto samples = s.sequence - m.sent_after;
  const bool ended = m.seen_playing && s.runtime_state == kRuntimeStopped && still;
  const bool never_ran = !m.seen_playing && static_cast<double>(samples) > 2.0 * config_.rtde_frequency;
  if (ended || never_ran) {
    const std::string why =
        !ended ? "the controller did not run the script within 2 s (is it in remote control mode?)"
        : m.velocity ? "the speedj hold of " + urscript::number(config_.speedj_hold_s) +
                           " s ran out with no new speed_joints: the controller stopped the arm"
                     : "the controller's program ended before the target was reached";
    const CommandId id = m.id;
    motion_.reset();
    state_.moving = false;
    fail(id, why);
  }
}

void UrBackend::sync(std::int64_t until_ns) {
  UrSample s;
  bool connected = false, have = false, gripper_active = false;
  std::string reason;
  int gripper_pos = 0, gripper_obj = 0;
  std::uint64_t gripper_seq = 0;
  {
    std::lock_guard lock(io_->m);
    s = io_->sample;
    connected = io_->connected;
    have = io_->have_sample;
    reason = io_->lost_reason;
    gripper_active = io_->gripper_active;
    gripper_pos = io_->gripper_pos;
    gripper_obj = io_->gripper_obj;
    gripper_seq = io_->gripper_seq;
    for (auto& e : io_->events) events_.push_back(std::move(e));
    io_->events.clear();
  }
  state_.time_ns = std::max(state_.time_ns, until_ns);
  const bool was_available = state_.available;
  state_.available = connected && have && (!config_.gripper || gripper_active);
  if (state_.available && !was_available)
    events_.push_back({"connected", "connected to the controller at " + config_.host +
                                        (config_.gripper ? ", gripper activated" : "")});
  if (!connected || !have) {
    CommandId last = std::max(motion_ ? motion_->id : 0, gripper_command_);
    motion_.reset();
    gripper_command_ = 0;
    state_.moving = state_.gripper_moving = state_.compliant = false;
    state_.velocities.setZero();
    if (last) fail(last, "connection to the controller lost: " + reason);
    return;
  }
  state_.joints = s.q;
  state_.velocities = s.qd;
  if (!safety_ok(s.safety_mode)) {
    if (s.safety_mode != last_safety_mode_)
      events_.push_back({"safety", std::string("the controller reports safety mode ") + safety_name(s.safety_mode)});
    CommandId last = std::max(motion_ ? motion_->id : 0, gripper_command_);
    motion_.reset();
    gripper_command_ = 0;
    state_.moving = state_.gripper_moving = state_.compliant = false;
    if (last) fail(last, std::string("safety stop on the controller: ") + safety_name(s.safety_mode));
  } else if (!safety_ok(last_safety_mode_)) {
    events_.push_back({"safety_cleared", std::string("the controller reports safety mode ") + safety_name(s.safety_mode) +
                                             " again (after " + safety_name(last_safety_mode_) + ")"});
  }
  last_safety_mode_ = s.safety_mode;
  if (motion_) check_motion(s);
  if (config_.gripper) {
    state_.gripper = robotiq::closure_of(static_cast<std::uint8_t>(gripper_pos));
    if (gripper_command_ && gripper_seq >= gripper_after_ + 2) {
      const bool arrived = gripper_obj == 3 && std::abs(gripper_pos - int(gripper_target_)) <= config_.gripper_tolerance;
      if (gripper_obj == 1 || gripper_obj == 2 || arrived) {
        state_.completed = std::max(state_.completed, gripper_command_);
        gripper_command_ = 0;
      }
    }
    state_.gripper_moving = gripper_command_ != 0;
  }
}

}  // namespace aura::action
