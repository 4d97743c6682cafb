// The prog executor's config (its schema is kSchema; docs/plugins.md lists the keys).
// read_config() validates the text against the schema and throws aura::sdk::Error
// (AURA_INVALID_ARGUMENT) naming every wrong key; what it returns needs no further checks
// except those that need the task (initial_position, initial_joints' limits, event_log).
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "aura/action/motion_guard.hpp"
#include "aura/action/sim_robot.hpp"
#include "aura/action/ur_backend.hpp"

namespace prog {

inline constexpr const char* kSchema = R"schema({
  "type": "object",
  "additionalProperties": false,
  "properties": {
    "backend": {"description": "robot backend: \"sim\" (the twin) or {\"ur\": {...}} (a real UR controller)",
                "oneOf": [{"enum": ["sim"]},
                          {"type": "object", "additionalProperties": false, "required": ["ur"],
                           "properties": {"ur": {"$ref": "#/definitions/ur"}}}]},
    "speed_scale": {"type": "number", "exclusiveMinimum": 0, "maximum": 1},
    "control_period_s": {"type": "number", "minimum": 0.001, "maximum": 0.1},
    "joint_velocity": {"type": "number", "exclusiveMinimum": 0, "maximum": 3.15},
    "joint_acceleration": {"type": "number", "exclusiveMinimum": 0, "maximum": 40},
    "linear_velocity": {"type": "number", "exclusiveMinimum": 0, "maximum": 1},
    "linear_acceleration": {"type": "number", "exclusiveMinimum": 0, "maximum": 10},
    "gripper_stroke_time_s": {"type": "number", "exclusiveMinimum": 0, "maximum": 10},
    "initial_position": {"type": "string", "minLength": 1},
    "initial_joints": {"type": "array", "items": {"type": "number"}, "minItems": 6, "maxItems": 6},
    "live_thread": {"type": "boolean"},
    "evidence_rate_hz": {"type": "number", "minimum": 0, "maximum": 125},
    "event_log": {"type": "string", "minLength": 1},
    "programs": {"type": "string", "minLength": 1},
    "named_positions": {"type": "string", "minLength": 1},
    "planning": {"description": "joint moves that collide with the task's collision scene: plan around it with OMPL (docs/programs.md)",
                 "type": "object", "additionalProperties": false, "properties": {
      "default": {"description": "plan a colliding joint move that has no plan= argument", "type": "boolean"},
      "time_limit_s": {"type": "number", "exclusiveMinimum": 0, "maximum": 60},
      "seed": {"type": "integer", "minimum": 0, "maximum": 4294967295},
      "span_rad": {"type": "number", "exclusiveMinimum": 0, "maximum": 12.57}}}
  },
  "definitions": {
    "port": {"type": "integer", "minimum": 1, "maximum": 65535},
    "byte": {"type": "integer", "minimum": 0, "maximum": 255},
    "seconds": {"type": "number", "exclusiveMinimum": 0, "maximum": 60},
    "positive": {"type": "number", "exclusiveMinimum": 0},
    "six": {"type": "array", "items": {"type": "number"}, "minItems": 6, "maxItems": 6},
    "ur": {
      "type": "object", "additionalProperties": false, "required": ["host"],
      "properties": {
        "host": {"type": "string", "minLength": 1},
        "rtde_port": {"$ref": "#/definitions/port"}, "secondary_port": {"$ref": "#/definitions/port"},
        "dashboard_port": {"$ref": "#/definitions/port"}, "gripper_port": {"$ref": "#/definitions/port"},
        "gripper": {"type": "boolean"},
        "rtde_frequency": {"type": "number", "exclusiveMinimum": 0, "maximum": 500},
        "joint_tolerance": {"$ref": "#/definitions/positive"}, "position_tolerance": {"$ref": "#/definitions/positive"},
        "orientation_tolerance": {"$ref": "#/definitions/positive"}, "still_velocity": {"$ref": "#/definitions/positive"},
        "stop_deceleration": {"$ref": "#/definitions/positive"},
        "gripper_speed": {"$ref": "#/definitions/byte"}, "gripper_force": {"$ref": "#/definitions/byte"},
        "connect_timeout_s": {"$ref": "#/definitions/seconds"}, "reconnect_interval_s": {"$ref": "#/definitions/seconds"},
        "stream_timeout_s": {"$ref": "#/definitions/seconds"}, "reply_timeout_s": {"$ref": "#/definitions/seconds"},
        "heartbeat_register": {"description": "input_int_register_N the host counts up; every moving program watches it",
                               "type": "integer", "minimum": 0, "maximum": 47},
        "heartbeat_timeout_s": {"description": "the arm stops when the heartbeat has not changed this long (at least 5 control periods)",
                                "type": "number", "exclusiveMinimum": 0, "maximum": 2},
        "force": {"type": "object", "additionalProperties": false, "properties": {
          "selection": {"type": "array", "items": {"enum": [0, 1]}, "minItems": 6, "maxItems": 6},
          "wrench": {"$ref": "#/definitions/six"},
          "limits": {"$ref": "#/definitions/six"}}}
      }
    }
  }
})schema";

struct Config {
  double speed_scale = 1.0;
  aura::action::SimConfig sim;
  std::optional<aura::action::UrConfig> ur;  // set: the real controller instead of the twin
  std::string initial_position;
  bool live_thread = false;
  double evidence_rate_hz = 5.0;
  std::string event_log;
  std::string programs = "programs";
  std::string named_positions;
  aura::action::MotionGuardOptions planning;  // used when the task has a collision scene
};

Config read_config(std::string_view text);

}  // namespace prog
