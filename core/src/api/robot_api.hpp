// robot_api.hpp (internal to aura_api) -- the robot-level External Control API's bodies
// (docs/api.md, "Robot control"): POST /api/robot/move, /api/robot/gripper and
// /api/robot/teach become a runtime::RobotCommand, or a 400 reply naming the field and
// what was expected; GET /api/robot/pose reads the arm from the world's extensions.robot.
// What the robot can reach, its limits and collisions are the skill executor's to check
// (the command runs as a generated program); this only checks the body's shape.
#pragma once

#include <variant>

#include <nlohmann/json.hpp>

#include "aura/api/api.hpp"
#include "aura/runtime/robot_command.hpp"

namespace aura::api {

using RobotBody = std::variant<runtime::RobotCommand, Reply>;

// {"position": NAME, "linear": false} | {"pose": {"position": [x, y, z], "orientation":
// [qw, qx, qy, qz]}} | {"joints": [6 angles]}, each with an optional "speed" in [0.01, 1].
RobotBody move_body(const nlohmann::json& body);
// {"action": "open" | "close"} | {"closure": c in [0, 1]}
RobotBody gripper_body(const nlohmann::json& body);
// {"name": NAME, "replace": false}
RobotBody teach_body(const nlohmann::json& body);

// {"t", "busy", "joints", "tcp", "gripper", "moving", "available", "positions"} from the
// snapshot's extensions.robot (null members before the executor's first report); the
// positions are the executor's names when it reported them, else the task's.
nlohmann::json robot_pose_json(const nlohmann::json& snapshot, const nlohmann::json& status, const task::Task& task);

}  // namespace aura::api
