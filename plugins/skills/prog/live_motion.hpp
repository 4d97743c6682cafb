// The prog executor's live scene and planned-path outputs (docs/robot.md, "The live scene",
// "Planning around obstacles"):
//  - use_live_scene(): at a skill's start, the task's motion checker is rebuilt from the
//    static scene plus the objects the world snapshot places (live_scene.hpp), except the
//    ones the skill acts on; returns what was added and the notes, for the host's log;
//  - motion_planned_event(): the world event {"type": "motion_planned", run, skill, program
//    file and line, instruction, waypoints (joint space, start first), tcp_m (the fingertip
//    point of each waypoint, base frame), length_rad, planning_time_s, scene} that a
//    planned joint move emits before the arm takes it.
#pragma once

#include <cstdint>
#include <map>
#include <string>

#include <nlohmann/json.hpp>

#include "aura/action/interpreter.hpp"
#include "aura/action/task_motion_check.hpp"

namespace prog {

struct LiveSceneUse {
  aura::action::LiveObjects objects;
  std::string log;      // what was added and left out; "" when nothing
  std::string unsized;  // the placed objects without geometry; "" when none
};

LiveSceneUse use_live_scene(aura::action::TaskMotionChecker& motions, const nlohmann::json& world,
                            const nlohmann::json& skill_definition, const std::map<std::string, std::string>& parameters);

nlohmann::json motion_planned_event(const aura::action::JointMove& move, const aura::action::Step& step, std::uint64_t run,
                                    const std::string& skill, double tool_length_m, const std::string& scene);

}  // namespace prog
