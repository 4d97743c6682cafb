// aura/runtime/robot_command.hpp -- an operator's robot-level request (the External Control
// API of paper §4: POST /api/robot/move, /gripper, /teach; docs/api.md).
//
// A move or a gripper command is not a path of its own to the arm: robot_program() writes
// it as a tiny .prog program (one set_speed line when a speed is asked, then one motion or
// gripper line), and the runtime runs that program on the task's prog skill executor like a
// skill's, so the executor's parse, joint limits, reach and collision check (docs/robot.md)
// apply unchanged and the stop reaches it the same way. A teach-in asks the same executor
// to save the arm's pose under a name (maintain {"action": "teach"}).
// The runtime's gates, in this order (robot_control.hpp): the run has not ended, no safety
// rule of the task holds (moves only), no operator stop is latched (moves only; POST
// /api/robot/recover releases it), the robot is idle (a teach-in: or teleoperated). THREAD:
// value types.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace aura::runtime {

struct RobotCommand {
  enum class Kind { move_to_position, move_to_pose, move_to_joints, gripper, teach };
  Kind kind = Kind::move_to_position;
  // move_to_position, teach: the position's name (letters, digits, _ - . as the program
  // language's names; the API checks it).
  std::string name;
  bool linear = false;  // move_to_position: movel (a straight line) instead of movej
  // move_to_pose: x y z (m) qw qx qy qz; move_to_joints: 6 angles (rad); gripper: one
  // closure in [0, 1] (0 open).
  std::vector<double> values;
  std::optional<double> speed;  // moves: set_speed(f) first, f in [0.01, 1]
  bool replace = false;         // teach: overwrite an existing name
  std::string description;      // teach: the entry's "description" ("" = none)
};

// The generated program's lines; empty for a teach-in. Numbers are written so they read
// back exactly (17 significant digits).
std::vector<std::string> robot_program(const RobotCommand& command);

// "move_to_position(home)", "gripper(0)", "teach(bench)": the run's label is
// "operator:" + this.
std::string describe(const RobotCommand& command);

}  // namespace aura::runtime
