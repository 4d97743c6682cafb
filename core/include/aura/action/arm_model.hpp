// aura/action/arm_model.hpp -- the UR5 as volumes: one capsule per link, plus the tool.
//
// The capsules are what collision checking (FCL) and speed-and-separation monitoring
// measure against. Each runs between two points of the arm in the robot base frame:
//   base      base origin .. shoulder joint (frame 0 .. frame 1 of the DH chain)
//   shoulder  the shoulder's sideways offset (UR5: 0.13585 m along joint 2's axis)
//   upper_arm shoulder .. elbow, on the offset line
//   forearm   elbow .. wrist 1
//   wrist_1   wrist 1 .. wrist 2 (d4 along joint 4's axis)
//   wrist_2   wrist 2 .. wrist 3 (d5)
//   wrist_3   wrist 3 .. flange (d6)
//   tool      flange .. flange + tool.length along the flange z axis (the gripper)
// Radii are the arm's outer casing, rounded up (UR5 user manual drawings); the model is an
// approximation for keeping distance, not the certified safety function of the controller.
// Pure and allocation-free; thread-safe.
#pragma once

#include <array>
#include <cstddef>
#include <string_view>

#include <Eigen/Dense>

#include "aura/action/kinematics.hpp"

namespace aura::action {

// A segment a..b swept by a sphere of `radius` (metres, base frame).
struct Capsule {
  std::string_view name;
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  double radius = 0.0;
};

// The gripper (or any tool) as a capsule along the flange z axis.
struct ToolVolume {
  double length = 0.16;  // m, flange to fingertips (Robotiq 2F-85 closed: ~0.16 m)
  double radius = 0.05;  // m
};

inline constexpr std::size_t kArmCapsuleCount = 8;
using ArmCapsules = std::array<Capsule, kArmCapsuleCount>;

// Index of each capsule in ArmCapsules.
enum class ArmLink : std::size_t { base, shoulder, upper_arm, forearm, wrist_1, wrist_2, wrist_3, tool };

namespace ur5 {

// The arm's capsules at configuration q, with `tool` on the flange.
ArmCapsules capsules(const Joints& q, const ToolVolume& tool = {});

}  // namespace ur5

// Distance from a point to a capsule's surface (negative inside it).
double distance_to_capsule(const Eigen::Vector3d& point, const Capsule& capsule);

}  // namespace aura::action
