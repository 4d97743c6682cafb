#include "aura/action/arm_model.hpp"

#include <algorithm>

namespace aura::action {

namespace {

// UR5 casing radii (m), rounded up from the user manual's drawings.
constexpr double kBaseRadius = 0.075;
constexpr double kShoulderRadius = 0.065;
constexpr double kUpperArmRadius = 0.060;
constexpr double kForearmRadius = 0.050;
constexpr double kWristRadius = 0.045;
// The shoulder's sideways offset along joint 2's axis, which the DH chain folds into d4.
constexpr double kShoulderOffset = 0.13585;
// The elbow's offset back towards the base plane (0.13585 - 0.1197 + 0.093 = d4).
constexpr double kElbowOffset = 0.1197;

}  // namespace

namespace ur5 {

ArmCapsules capsules(const Joints& q, const ToolVolume& tool) {
  const auto f = joint_frames(q);
  // Joint 2's axis is frame 1's z; the upper arm and forearm run parallel to the DH line,
  // offset sideways along it.
  const Eigen::Vector3d side = f[1].linear().col(2);
  const Eigen::Vector3d shoulder = f[1].translation();
  const Eigen::Vector3d shoulder_out = shoulder + kShoulderOffset * side;
  const Eigen::Vector3d elbow_out = f[2].translation() + kShoulderOffset * side;
  const Eigen::Vector3d elbow_in = f[2].translation() + (kShoulderOffset - kElbowOffset) * side;
  const Eigen::Vector3d wrist_1 = f[3].translation() + (kShoulderOffset - kElbowOffset) * side;
  const Eigen::Vector3d flange = f[6].translation();
  const Eigen::Vector3d tip = flange + tool.length * f[6].linear().col(2);
  return ArmCapsules{{
      {"base", Eigen::Vector3d::Zero(), shoulder, kBaseRadius},
      {"shoulder", shoulder, shoulder_out, kShoulderRadius},
      {"upper_arm", shoulder_out, elbow_out, kUpperArmRadius},
      {"forearm", elbow_in, wrist_1, kForearmRadius},
      {"wrist_1", wrist_1, f[4].translation(), kWristRadius},
      {"wrist_2", f[4].translation(), f[5].translation(), kWristRadius},
      {"wrist_3", f[5].translation(), flange, kWristRadius},
      {"tool", flange, tip, tool.radius},
  }};
}

}  // namespace ur5

double distance_to_capsule(const Eigen::Vector3d& point, const Capsule& capsule) {
  const Eigen::Vector3d ab = capsule.b - capsule.a;
  const double length_sq = ab.squaredNorm();
  const double t = length_sq > 0.0 ? std::clamp((point - capsule.a).dot(ab) / length_sq, 0.0, 1.0) : 0.0;
  return (point - (capsule.a + t * ab)).norm() - capsule.radius;
}

}  // namespace aura::action
