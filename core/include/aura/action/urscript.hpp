// aura/action/urscript.hpp -- URScript for the UR controller backend (docs/robot.md).
//
//  - Rotation vectors: URScript poses are p[x, y, z, rx, ry, rz], where (rx, ry, rz) is the
//    rotation axis times the angle in radians (angle in [0, pi]). to_rotation_vector and
//    from_rotation_vector convert to and from the unit quaternions of .prog / Pose.
//  - Scripts: each command is one complete program `def NAME(): ... end` sent to the
//    secondary client interface (TCP 30002); a new program replaces the one running.
//    Speeds and accelerations are the configured limits times the motion's speed fraction.
//  - Velocity mode: speedj(qd, a, t) accelerates to the joint velocities `qd` and holds them
//    for the hold time t, then the program decelerates (stopj(a)) and ends: a host that stops
//    sending programs leaves the arm moving for at most t. A new program replaces it sooner.
//  - Heartbeat watchdog: every program that moves the arm (movej, movel, speedj, force_mode) watches
//    input_int_register_<register_index>, which the host counts up every control period over
//    RTDE. When the register has not changed for `timeout_s` of controller time the program
//    stops the arm -- end_force_mode() in force mode, stopj(deceleration) -- and halts, so a
//    dead host never leaves the arm moving or compliant. The motion runs in a thread
//    (`aura_motion`) while the program's main loop checks the register every control cycle
//    (sync()), and the watchdog kills that thread before its stopj (two threads must not
//    command the arm at once); force mode's keep-alive loop is itself the watch loop. The
//    stopping programs (stopj, end_force_mode) end by themselves and carry no watchdog.
//  - Numbers are written locale-independently with enough digits to round-trip a double.
// Pure functions, thread-safe.
#pragma once

#include <array>
#include <string>

#include "aura/action/kinematics.hpp"

namespace aura::action::urscript {

Eigen::Vector3d to_rotation_vector(const Eigen::Quaterniond& q);
Eigen::Quaterniond from_rotation_vector(const Eigen::Vector3d& r);

// p[x, y, z, rx, ry, rz] of a pose, and back.
std::array<double, 6> to_ur_pose(const Pose& pose);
Pose from_ur_pose(const std::array<double, 6>& p);

// The limits a motion at speed fraction 1 uses.
struct MotionLimits {
  double joint_velocity = 1.05;      // rad/s   (movej v)
  double joint_acceleration = 1.4;   // rad/s^2 (movej a)
  double linear_velocity = 0.25;     // m/s     (movel v)
  double linear_acceleration = 1.2;  // m/s^2   (movel a)
};

// force_mode(task_frame, selection, wrench, type, limits) for compliant(on).
struct ForceMode {
  std::array<double, 6> task_frame = {0, 0, 0, 0, 0, 0};  // base frame
  std::array<int, 6> selection = {0, 0, 1, 0, 0, 0};      // compliant axes
  std::array<double, 6> wrench = {0, 0, 0, 0, 0, 0};      // N, Nm along compliant axes
  int type = 2;                                           // frame used as given
  std::array<double, 6> limits = {0.1, 0.1, 0.1, 0.35, 0.35, 0.35};  // m/s, rad/s or m, rad
};

// The heartbeat a moving program watches.
struct Watchdog {
  int register_index = 24;    // input_int_register_N, 0..47
  double timeout_s = 0.3;     // unchanged this long (controller time) = the host is gone
  double deceleration = 3.0;  // rad/s^2 of the stopj then
};

std::string number(double value);

std::string movej(const std::string& name, const Joints& target, double speed, const MotionLimits& limits,
                  const Watchdog& watchdog);
std::string movel(const std::string& name, const Pose& target, double speed, const MotionLimits& limits,
                  const Watchdog& watchdog);
// Joint velocity mode for `hold_s` seconds (then stopj(acceleration)), watched like a motion.
std::string speedj(const std::string& name, const Joints& velocity, double acceleration, double hold_s,
                   const Watchdog& watchdog);
// Enters force mode and keeps the program running, watching the heartbeat (force mode ends
// with its program).
std::string force_mode(const std::string& name, const ForceMode& force, const Watchdog& watchdog);
std::string end_force_mode(const std::string& name);
// Decelerates the arm at `deceleration` rad/s^2 and ends.
std::string stopj(const std::string& name, double deceleration);

}  // namespace aura::action::urscript
