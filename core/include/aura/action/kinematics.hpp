// aura/action/kinematics.hpp -- UR5 kinematics (paper §3.6, DESIGN §8).
//
// Standard Denavit-Hartenberg model of the UR5 (d1 0.089159, a2 -0.425, a3 -0.39225,
// d4 0.10915, d5 0.09465, d6 0.0823; alpha = pi/2, 0, 0, pi/2, -pi/2, 0). Angles are radians,
// lengths metres, poses are the tool flange in the robot base frame.
//
//  - forward(q): flange pose. jacobian(q): geometric Jacobian in the base frame, rows
//    (vx, vy, vz, wx, wy, wz).
//  - analytic_ik(T): every closed-form solution (up to 8), each tagged with its branch
//    (bit 0 shoulder, bit 1 wrist, bit 2 elbow; see branch_of), angles in (-pi, pi].
//  - regularized_ik(T, q_ref): Eq. 8 of the paper, argmin |FK(q) - T|^2 + lambda |q - q_ref|^2,
//    solved by damped least squares seeded at q_ref, then polished so the pose is met
//    exactly; it stays on q_ref's kinematic branch for the short offsets moverelative makes.
//  - closest_solution(T, q_ref, limits): the analytic solution (with 2*pi shifts inside the
//    limits) nearest to q_ref in joint space.
// All functions are pure, allocation-free and thread-safe.
#pragma once

#include <array>
#include <optional>

#include <Eigen/Dense>
#include <Eigen/Geometry>

namespace aura::action {

using Joints = Eigen::Matrix<double, 6, 1>;
using Jacobian = Eigen::Matrix<double, 6, 6>;

// A Cartesian pose in the base frame: position (m) and unit quaternion.
struct Pose {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
};

Eigen::Isometry3d to_isometry(const Pose& pose);
Pose to_pose(const Eigen::Isometry3d& transform);

// Position limits (rad) and the velocity (rad/s) and acceleration (rad/s^2) a motion may use.
struct JointLimits {
  Joints lower;
  Joints upper;
  Joints max_velocity;
  Joints max_acceleration;

  bool contains(const Joints& q, double tolerance = 1e-9) const;
  // UR5: +-2*pi on every joint; 1.05 rad/s and 1.4 rad/s^2 (the URScript movej defaults).
  static JointLimits ur5();
};

namespace ur5 {

inline constexpr double d1 = 0.089159;
inline constexpr double a2 = -0.425;
inline constexpr double a3 = -0.39225;
inline constexpr double d4 = 0.10915;
inline constexpr double d5 = 0.09465;
inline constexpr double d6 = 0.0823;

Eigen::Isometry3d forward(const Joints& q);
// The base frame and the frame after each of the six joints (frames[6] = forward(q)).
std::array<Eigen::Isometry3d, 7> joint_frames(const Joints& q);
Jacobian jacobian(const Joints& q);

struct IkSolution {
  Joints q;
  int branch = 0;  // bit 0 shoulder, bit 1 wrist, bit 2 elbow
};

struct IkSolutions {
  std::array<IkSolution, 8> solutions;
  int count = 0;
  const IkSolution* begin() const { return solutions.data(); }
  const IkSolution* end() const { return solutions.data() + count; }
};

// Branch of a configuration: shoulder (which side of the base the wrist centre is on),
// wrist (sign of sin q5) and elbow (sign of sin q3), as analytic_ik tags its solutions.
int branch_of(const Joints& q);

IkSolutions analytic_ik(const Eigen::Isometry3d& target);

// The solution on `branch`, if that branch reaches the target.
std::optional<Joints> solution_on_branch(const Eigen::Isometry3d& target, int branch);

std::optional<Joints> closest_solution(const Eigen::Isometry3d& target, const Joints& q_ref,
                                       const JointLimits& limits);

struct RegularizedIkOptions {
  double lambda = 1e-3;          // weight of |q - q_ref|^2 in Eq. 8
  double damping = 1e-6;         // Levenberg damping of each step
  int max_iterations = 50;
  double position_tolerance = 1e-7;     // m
  double orientation_tolerance = 1e-7;  // rad
  double max_step = 0.5;         // rad per joint per iteration
};

struct RegularizedIkResult {
  Joints q;
  double position_error = 0.0;     // m, |p(q) - p_target|
  double orientation_error = 0.0;  // rad
  int iterations = 0;
  bool converged = false;
};

RegularizedIkResult regularized_ik(const Eigen::Isometry3d& target, const Joints& q_ref,
                                   const RegularizedIkOptions& options = {});

// Pose error (position, rotation vector) taking `from` to `to`, in the base frame.
Eigen::Matrix<double, 6, 1> pose_error(const Eigen::Isometry3d& from, const Eigen::Isometry3d& to);

// Wraps an angle into (-pi, pi].
double wrap_angle(double angle);

}  // namespace ur5
}  // namespace aura::action
