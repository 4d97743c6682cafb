// aura/teleop/teleop_input.hpp -- one reading of a teleoperation input device.
//
// Every input device (aura/teleop/spacemouse.hpp, ...) hands its consumer the same value:
// a twist command in the robot's base frame and a deadman. The consumer moves the robot
// only while `deadman` is true and readings keep arriving; deadman false means "stop now"
// (the device let go, or its connection is gone), whatever the twist says. A plain value:
// copy it freely, across threads.
#pragma once

#include <string>

#include <Eigen/Core>

namespace aura::teleop {

struct TeleopInput {
  // vx vy vz [m/s], then wx wy wz [rad/s], in the robot base frame.
  Eigen::Matrix<double, 6, 1> twist = Eigen::Matrix<double, 6, 1>::Zero();
  bool deadman = false;
  std::string device;  // which device produced it, e.g. "spacemouse: SpaceNavigator"
};

}  // namespace aura::teleop
