// aura/action/urscript.hpp -- URScript for the UR controller backend (docs/robot.md).
//
//  - Rotation vectors: URScript poses are p[x, y, z, rx, ry, rz], where (rx, ry, rz) is the
//    rotation axis times the angle in radians (angle in [0, pi]). to_rotation_vector and
//    from_rotation_vector convert to and from the unit quaternions of .prog / Pose.
//  - Scripts: each command is one complete program `def NAME(): ... end` sent to the
//    secondary client interface (TCP 30002); a new program replaces the one running.
//    Speeds and accelerations are the configured limits times the motion's speed fraction.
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

std::string number(double value);

std::string movej(const std::string& name, const Joints& target, double speed, const MotionLimits& limits);
std::string movel(const std::string& name, const Pose& target, double speed, const MotionLimits& limits);
// Enters force mode and keeps the program running (force mode ends with its program).
std::string force_mode(const std::string& name, const ForceMode& force);
std::string end_force_mode(const std::string& name);
// Decelerates the arm at `deceleration` rad/s^2 and ends.
std::string stopj(const std::string& name, double deceleration);

}  // namespace aura::action::urscript
