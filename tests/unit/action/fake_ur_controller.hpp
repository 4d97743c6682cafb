// A local stand-in for a UR controller with a Robotiq gripper, for tests of UrBackend.
//
// It listens on four ephemeral ports of 127.0.0.1 and speaks the real protocols: RTDE v2
// (handshake, output recipe, DATA_PACKAGEs at the requested frequency, a TEXT_MESSAGE on
// connect, an input recipe of input_int_register_N and the client's data packages for it),
// URScript programs on a secondary-interface port (movej, movel, speedj, stopj, force_mode,
// end_force_mode), dashboard lines and the gripper's ASCII commands. One thread simulates
// the arm each RTDE period: joints move toward the scripted target at the script's speed,
// all arriving together; the TCP pose is the UR5 forward kinematics. speedj(qd, a=A, t=T)
// ramps every joint's velocity toward qd at A (times the speed slider, like the sim twin:
// velocity f, acceleration f^2) from the arm's velocity when the program starts, holds it
// for T simulated seconds, then the arm stops (the program's stopj) and the program ends.
// Heartbeat watchdog: a program that declares one (the register its loop reads with
// read_input_integer_register, the timeout its unchanged time is compared with after
// get_steptime(), and the statements of its timeout branch) is watched as the controller
// would run it: while the program runs, when the register has not changed for longer than
// the timeout (wall-clock time, like the host's heartbeat; time_scale does not apply), the
// arm stops where it is (velocities zero, force mode ended when the branch says so, the
// program ended) and the stop is recorded. The statements before the watch loop are the
// program's motion. Every input register write is recorded with its time. The speed slider
// inputs (speed_slider_mask UINT32, speed_slider_fraction DOUBLE) may join the input recipe.
// Faults on request: a protective stop, an emergency stop, dropped connections (optionally
// refusing new ones), input registers another client already uses (IN_USE). As the real
// controller, the dashboard refuses `unlock protective stop` until unlock_delay_s after the
// stop, never clears an emergency stop, and `power on` does nothing while the emergency
// stop button is pressed.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "aura/action/ur_backend.hpp"

namespace aura::test {

struct FakeUrOptions {
  double time_scale = 1.0;        // simulated seconds per wall-clock second (motion, gripper)
  double gripper_stroke_s = 0.2;  // 0 -> 255
  double activation_s = 0.05;
  double unlock_delay_s = 5.0;    // simulated s after a protective stop before it may be unlocked
  action::Joints initial = (action::Joints() << 0.0, -1.5708, 1.5708, -1.5708, -1.5708, 0.0).finished();
  std::vector<int> registers_in_use;  // input_int_register_N another client writes: IN_USE
  bool slider_in_use = false;         // the speed slider inputs answer IN_USE
  // A stalled arm: a motion program runs (runtime_state PLAYING) but the joints never move,
  // so the arm never reports arrival (what a motion timeout is for).
  bool never_arrive = false;
};

using FakeClock = std::chrono::steady_clock;

struct RegisterWrite {
  FakeClock::time_point at;
  int register_index = 0;
  std::int32_t value = 0;
};

// A write of the speed slider inputs (speed_slider_mask, speed_slider_fraction).
struct SliderWrite {
  FakeClock::time_point at;
  std::uint32_t mask = 0;
  double fraction = 0.0;
};

struct WatchdogStop {
  FakeClock::time_point at;           // when the watchdog stopped the arm
  FakeClock::time_point last_change;  // when the register last changed before that
  std::string program;                // the program it ended
  bool ended_force_mode = false;
  action::Joints joints;              // where the arm stopped
};

class FakeUrController {
 public:
  explicit FakeUrController(FakeUrOptions options = {});
  ~FakeUrController();
  FakeUrController(const FakeUrController&) = delete;
  FakeUrController& operator=(const FakeUrController&) = delete;

  // A backend config pointing at this controller (fast reconnects and timeouts for tests;
  // stream and heartbeat timeouts of 1 s, lenient for a loaded test machine).
  action::UrConfig backend_config() const;

  void protective_stop();
  // The emergency stop button: safety mode ROBOT_EMERGENCY_STOP and the arm powered off,
  // until released (then it stays POWER_OFF until "power on" and "brake release").
  void emergency_stop();
  void release_emergency_stop();
  int robot_mode() const;
  void power_off();  // robot mode POWER_OFF until the dashboard's "power on" and "brake release"
  // Closes every client connection; while `refuse`, new connections are closed at once.
  void drop_connections(bool refuse);
  void accept_connections();
  // Writes a package header with size 1 (below the 3-byte minimum) to every RTDE client.
  void send_malformed_rtde();

  action::Joints joints() const;
  bool moving() const;  // a movej / movel target or a speedj runs
  bool force_mode() const;
  int gripper_position() const;  // 0..255
  int safety_mode() const;
  std::uint64_t ticks() const;   // data packages streamed
  std::vector<std::string> scripts() const;
  std::vector<std::string> dashboard_commands() const;
  std::vector<std::string> gripper_commands() const;
  std::vector<RegisterWrite> register_writes() const;
  std::vector<WatchdogStop> watchdog_stops() const;
  // Every write that changed the speed slider (mask or fraction), in order. While the mask
  // is 1 the arm moves at the fraction of its scripted speed and speed_scaling reports it.
  std::vector<SliderWrite> slider_writes() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace aura::test
