// aura/action/ur_backend.hpp -- a real UR controller (CB3 or e-Series) as a RobotBackend,
// without ROS (docs/robot.md).
//
// Four TCP connections to the controller, opened and re-opened by one I/O thread:
//  - RTDE (30004): protocol version 2, an output recipe (timestamp, actual_q, actual_qd,
//    actual_TCP_pose, runtime_state, robot_mode, safety_mode, speed_scaling) streamed at
//    `rtde_frequency`. The newest sample is the arm's state. One input recipe,
//    input_int_register_<heartbeat_register>: the heartbeat; with speed_slider also
//    speed_slider_mask (1) and speed_slider_fraction, the pendant's speed slider, which
//    set_speed_fraction() sets (sent with every heartbeat).
//  - Secondary client interface (30002): each motion is one URScript program (urscript.hpp);
//    so is each speed_joints: speedj(qd, a, speedj_hold_s) in a watched thread, so the
//    controller itself brakes the arm when no new program follows within the hold.
//  - Dashboard server (29999): `stop`; on the operator's request `close safety popup`,
//    `unlock protective stop`, `power on`, `brake release`.
//  - Robotiq URCap socket (63352, optional): activation, SET POS/SPE/FOR/GTO, GET POS/OBJ.
//
// Completion: a motion is complete when a sample newer than its script shows the arm at the
// target (joints within joint_tolerance, or the TCP within position/orientation tolerance)
// and every joint slower than still_velocity. A velocity command (speed_joints) runs until
// the next speed_joints replaces it (it completes then) or its program ends: a zero velocity
// is a stopj(a) program that completes when a sample shows every joint slower than
// still_velocity; a non-zero one fails when its hold ran out (no speed_joints followed in
// speedj_hold_s) and the controller stopped the arm. Joint limits are the controller's: a
// joint at its limit is a protective stop (below). The speed slider scales speedj as it
// scales every motion. A safety mode other than normal/reduced
// (protective stop, emergency stop, ...) fails the running command and queues a "safety"
// event; the backend never clears it itself (clear_protective_stop() is for the operator).
// When the controller reports normal or reduced again a "safety_cleared" event follows.
// Commands also fail at once while the robot mode is not RUNNING (powered off, brakes
// engaged: power_on() and brake_release() are the operator's).
// A connection lost (an error, EOF, or no RTDE package for stream_timeout_s) fails the
// running command, makes the backend unavailable (state().available false, a
// "connection_lost" event) and every command fails until the I/O thread has reconnected
// and the gripper is active again (a "connected" event).
//
// Heartbeat: while connected, the I/O thread counts the heartbeat register up once per
// control period (1 / rtde_frequency), whatever the owner thread does. Every program that
// moves the arm watches it (urscript.hpp) and stops the arm -- stopj, end_force_mode() when
// compliant -- and halts when it has not changed for heartbeat_timeout_s: a killed or
// crashed host, a dead I/O thread or a cut cable stop the arm within that time.
//
// Time: sync(until_ns) takes the newest sample and sets state().time_ns = until_ns (host
// time). stop() and pause() write their URScript stopj (and the dashboard `stop`) before
// they return, so the controller acts on them within one RTDE period; resume() re-sends the
// held motion's script. The owner thread calls the RobotBackend methods; the I/O thread only
// reads sockets, polls the gripper and writes the heartbeat (the only writer of the RTDE
// socket once connected).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "aura/action/robot_backend.hpp"
#include "aura/action/urscript.hpp"

namespace aura::action {

struct UrConfig {
  std::string host = "192.168.1.10";
  std::uint16_t rtde_port = 30004;
  std::uint16_t secondary_port = 30002;
  std::uint16_t dashboard_port = 29999;
  std::uint16_t gripper_port = 63352;
  bool gripper = true;                 // a Robotiq gripper behind the URCap socket
  double rtde_frequency = 125.0;       // Hz: CB3 up to 125, e-Series up to 500
  urscript::MotionLimits limits;       // at speed fraction 1
  urscript::ForceMode force;           // compliant(on)
  double joint_tolerance = 0.002;      // rad
  double position_tolerance = 0.001;   // m
  double orientation_tolerance = 0.01; // rad
  double still_velocity = 0.005;       // rad/s, every joint
  double stop_deceleration = 3.0;      // rad/s^2 of stopj on pause/stop
  double speedj_hold_s = 0.05;         // s, (0, 1]: a speed_joints program holds its velocity this long
  std::uint8_t gripper_speed = 255, gripper_force = 100;
  double gripper_tolerance = 3;        // of 255: at the requested position
  double connect_timeout_s = 1.0;
  double reconnect_interval_s = 1.0;
  double stream_timeout_s = 0.5;       // no RTDE package for this long = connection lost
  double reply_timeout_s = 1.0;        // dashboard / gripper replies
  int heartbeat_register = 24;         // input_int_register_N (0..47) the host counts up
  double heartbeat_timeout_s = 0.3;    // s; at least 5 control periods, at most 2 s
  bool speed_slider = false;           // the host owns the speed slider (set_speed_fraction)
};

// One row of the output recipe, as decoded.
struct UrSample {
  double timestamp = 0.0;  // controller time, s
  Joints q = Joints::Zero(), qd = Joints::Zero();
  std::array<double, 6> tcp{};  // p[x, y, z, rx, ry, rz]
  int runtime_state = 0, robot_mode = 0, safety_mode = 0;
  double speed_scaling = 0.0;
  std::uint64_t sequence = 0;  // increases by one per data package
};

// The names the controller uses for RTDE safety_mode and robot_mode values
// ("PROTECTIVE_STOP", "RUNNING", ...; "UNKNOWN" outside the table).
std::string ur_safety_mode_name(int mode);
std::string ur_robot_mode_name(int mode);

// What UrBackend::clear_protective_stop() did.
struct UrRecovery {
  bool cleared = false;           // false: nothing needed clearing (normal and running)
  std::vector<std::string> done;  // each dashboard command sent, "command: the controller's reply"
  std::string safety_mode, robot_mode;  // as the controller reports them afterwards
};

// The controller cannot be recovered now: `retry_later` when the refusal passes by itself
// (the controller's 5 s wait after a protective stop), false when it needs the pendant or a
// person (an emergency stop, a fault, no connection).
class UrRecoveryRefused : public std::runtime_error {
 public:
  UrRecoveryRefused(const std::string& why, bool retry_later, std::vector<std::string> done)
      : std::runtime_error(why), retry_later_(retry_later), done_(std::move(done)) {}
  bool retry_later() const { return retry_later_; }
  const std::vector<std::string>& done() const { return done_; }

 private:
  bool retry_later_;
  std::vector<std::string> done_;
};

class UrBackend final : public RobotBackend {
 public:
  // Starts the I/O thread, which connects in the background (state().available is false
  // until it has). start_time_ns is the host time of the first state. Throws
  // std::invalid_argument naming the field when rtde_frequency, heartbeat_register or
  // heartbeat_timeout_s or speedj_hold_s is out of range.
  UrBackend(UrConfig config, std::int64_t start_time_ns);
  ~UrBackend() override;

  std::int64_t control_period_ns() const override;
  void sync(std::int64_t until_ns) override;
  const RobotState& state() const override { return state_; }
  std::vector<BackendEvent> take_events() override;

  CommandId move_joints(const Joints& target, double speed) override;
  CommandId move_linear(const Pose& target, double speed) override;
  // Velocities within limits.joint_velocity, acceleration in (0, limits.joint_acceleration].
  CommandId speed_joints(const Joints& velocity, double acceleration) override;
  CommandId set_gripper(double position) override;
  CommandId set_compliant(bool on) override;
  void pause() override;
  void resume() override;
  void stop() override;
  // Needs speed_slider (throws std::logic_error otherwise): the fraction goes out over RTDE
  // within one control period. Throws std::invalid_argument outside (0, 1].
  void set_speed_fraction(double fraction) override;

  // Operator requests through the dashboard server; each returns the controller's reply
  // line, or throws std::runtime_error when it is not connected or does not answer.
  std::string dashboard(const std::string& command);
  std::string power_on() { return dashboard("power on"); }
  std::string brake_release() { return dashboard("brake release"); }
  std::string unlock_protective_stop() { return dashboard("unlock protective stop"); }

  // The operator's recovery from a protective stop, through the dashboard server: in a
  // protective stop `close safety popup` and `unlock protective stop`, then (powered off)
  // `power on` and (brakes engaged) `brake release`, each time waiting up to `wait_s` for
  // the RTDE stream to show the new mode. Throws UrRecoveryRefused with the reason (and
  // what it did so far) when the controller refuses or the stop is not one to clear
  // remotely (emergency stop, safeguard stop, violation, fault). Blocks while it waits.
  UrRecovery clear_protective_stop(double wait_s = 5.0);

  UrSample last_sample() const;
  const UrConfig& config() const { return config_; }

 private:
  struct Io;
  struct Motion;
  CommandId fail(CommandId id, std::string why);
  bool check_available(CommandId id);
  void send_motion();
  void check_motion(const UrSample& s);
  UrSample wait_for_sample(const std::function<bool(const UrSample&)>& done, double wait_s);

  UrConfig config_;
  RobotState state_;
  CommandId next_id_ = 1;
  std::unique_ptr<Motion> motion_;
  CommandId gripper_command_ = 0;
  std::uint64_t gripper_after_ = 0;  // gripper reading sequence the command was sent at
  std::uint8_t gripper_target_ = 0;
  int last_safety_mode_ = 1;
  std::unique_ptr<Io> io_;
  std::vector<BackendEvent> events_;
};

}  // namespace aura::action
