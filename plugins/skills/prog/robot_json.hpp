// The prog executor's JSON for what the arm and its programs do: joint vectors, the robot
// telemetry of extensions.robot, event_log lines, and the ABI's run states.
#pragma once

#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "aura/action/interpreter.hpp"
#include "aura/action/kinematics.hpp"
#include "aura/action/robot_backend.hpp"

namespace prog {

nlohmann::json joints_json(const aura::action::Joints& q);
// {"position": [x, y, z], "orientation": [qw, qx, qy, qz]}
nlohmann::json pose_json(const aura::action::Pose& p);
// joints, tcp (the flange pose, FK of the joints, in the base frame), gripper, compliant,
// moving (arm or gripper), available.
nlohmann::json robot_state_json(const aura::action::RobotState& s);
// The program fields of the telemetry: run, skill, program_state, and the current step's
// program, instruction and line (null once the program has ended).
void add_program_state(nlohmann::json& robot, const aura::action::Interpreter& interpreter, std::uint64_t run,
                       const std::string& skill);
// One event_log line: run, skill, program, file, line, instruction, start, end, result,
// and the planned path when the step had one.
nlohmann::json event_line(const aura::action::ProgramEvent& e, std::uint64_t run, const std::string& skill);
// AURA_RUN_*: a paused program is still running; stopped is cancelled; interrupted failed.
std::int32_t run_state(aura::action::RunState s);

}  // namespace prog
