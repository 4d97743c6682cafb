// The External Control API's generated programs (aura/runtime/robot_command.hpp): one line
// per command after a comment naming it, numbers that read back exactly, set_speed first.
#include <catch2/catch.hpp>

#include <string>
#include <vector>

#include "aura/runtime/robot_command.hpp"

using namespace aura::runtime;

TEST_CASE("robot commands become one-instruction programs") {
  RobotCommand named;
  named.name = "mold_above";
  CHECK(describe(named) == "move_to_position(mold_above)");
  CHECK(robot_program(named) ==
        std::vector<std::string>{"# move_to_position(mold_above): an operator's robot command (External Control API)",
                                 "movej(mold_above)"});
  named.linear = true;
  named.speed = 0.25;
  CHECK(robot_program(named).at(1) == "set_speed(0.25)");
  CHECK(robot_program(named).at(2) == "movel(mold_above)");

  RobotCommand pose;
  pose.kind = RobotCommand::Kind::move_to_pose;
  pose.values = {0.1, -0.3, 1e-5, 0.0, 1.0, 0.0, 0.0};
  CHECK(robot_program(pose).back() == "movel([0.1, -0.3, 1e-05], [0, 1, 0, 0])");

  RobotCommand joints;
  joints.kind = RobotCommand::Kind::move_to_joints;
  joints.values = {0.1234567890123456789, -1.57, 1.57, -1.57, -1.57, 0.0};
  CHECK(robot_program(joints).back() == "movej([0.12345678901234568, -1.57, 1.57, -1.57, -1.57, 0])");

  RobotCommand gripper;
  gripper.kind = RobotCommand::Kind::gripper;
  gripper.values = {1.0};
  CHECK(robot_program(gripper).back() == "closegripper");
  gripper.values = {0.0};
  CHECK(robot_program(gripper).back() == "opengripper");
  gripper.values = {0.4};
  CHECK(robot_program(gripper).back() == "gripper(0.4)");
  CHECK(describe(gripper) == "gripper(0.4)");

  RobotCommand teach;
  teach.kind = RobotCommand::Kind::teach;
  teach.name = "bench";
  CHECK(robot_program(teach).empty());
  CHECK(describe(teach) == "teach(bench)");
}
