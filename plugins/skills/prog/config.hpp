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
#include "aura/action/teleop_control.hpp"
#include "aura/action/ur_backend.hpp"

#include <nlohmann/json.hpp>

namespace prog {

inline constexpr const char* kSchema = R"schema({
  "type": "object",
  "additionalProperties": false,
  "properties": {
    "backend": {"description": "robot backend: \"sim\" (the twin) or {\"ur\": {...}} (a real UR controller)",
                "oneOf": [{"enum": ["sim"]},
                          {"type": "object", "additionalProperties": false, "required": ["ur"],
                           "properties": {"ur": {"$ref": "#/definitions/ur"}}}]},
    "speed_scale": {"type": "number", "minimum": 0.01, "maximum": 1},
    "control_period_s": {"type": "number", "minimum": 0.001, "maximum": 0.1},
    "joint_velocity": {"type": "number", "minimum": 0.01, "maximum": 3.15},
    "joint_acceleration": {"type": "number", "minimum": 0.01, "maximum": 40},
    "linear_velocity": {"type": "number", "minimum": 0.001, "maximum": 1},
    "linear_acceleration": {"type": "number", "minimum": 0.01, "maximum": 10},
    "motion_timeout": {"description": "every motion times out after its planned duration x factor + margin_s",
                       "type": "object", "additionalProperties": false, "properties": {
                         "factor": {"type": "number", "minimum": 1, "maximum": 100},
                         "margin_s": {"type": "number", "minimum": 0, "maximum": 600}}},
    "gripper_stroke_time_s": {"type": "number", "exclusiveMinimum": 0, "maximum": 10},
    "initial_position": {"type": "string", "minLength": 1},
    "initial_joints": {"type": "array", "items": {"type": "number"}, "minItems": 6, "maxItems": 6},
    "live_thread": {"type": "boolean"},
    "evidence_rate_hz": {"type": "number", "minimum": 0, "maximum": 125},
    "event_log": {"type": "string", "minLength": 1},
    "programs": {"type": "string", "minLength": 1},
    "named_positions": {"type": "string", "minLength": 1},
    "separation": {"$ref": "#/definitions/separation"},
    "teleop": {"description": "teleoperation: the limits of the velocity control (docs/teleop.md)",
               "type": "object", "additionalProperties": false, "properties": {
      "max_linear_velocity": {"type": "number", "exclusiveMinimum": 0, "maximum": 1},
      "max_angular_velocity": {"type": "number", "exclusiveMinimum": 0, "maximum": 3.15},
      "damping": {"type": "number", "exclusiveMinimum": 0, "maximum": 1},
      "joint_velocity_fraction": {"type": "number", "exclusiveMinimum": 0, "maximum": 1},
      "joint_acceleration_fraction": {"type": "number", "exclusiveMinimum": 0, "maximum": 1},
      "input_timeout_s": {"type": "number", "exclusiveMinimum": 0, "maximum": 2},
      "workspace": {"description": "the box the flange stays in, base frame (m)",
                    "type": "object", "additionalProperties": false, "required": ["min", "max"], "properties": {
        "min": {"$ref": "#/definitions/three"}, "max": {"$ref": "#/definitions/three"}}}}},
    "planning": {"description": "joint moves that collide with the task's collision scene: plan around it with OMPL (docs/programs.md)",
                 "type": "object", "additionalProperties": false, "properties": {
      "default": {"description": "plan a colliding joint move that has no plan= argument", "type": "boolean"},
      "time_limit_s": {"type": "number", "exclusiveMinimum": 0, "maximum": 60},
      "seed": {"type": "integer", "minimum": 0, "maximum": 4294967295},
      "span_rad": {"type": "number", "exclusiveMinimum": 0, "maximum": 12.57}}}
  },
  "definitions": {
    "separation": {
      "description": "speed and separation monitoring (docs/robot.md); every field is required",
      "type": "object", "additionalProperties": false,
      "required": ["keypoints", "human_speed_mps", "reaction_time_s", "stopping_time_s", "stopping_distance_m",
                   "intrusion_m", "human_uncertainty_m", "robot_uncertainty_m", "warning_margin_m", "min_speed_fraction",
                   "fraction_step", "resume_margin_m", "auto_resume", "max_keypoint_age_s", "when_unobserved", "tool"],
      "properties": {
        "keypoints": {"type": "string", "pattern": "^[A-Za-z0-9_]+([.][A-Za-z0-9_]+)*$"},
        "human_speed_mps": {"type": "number", "minimum": 0, "maximum": 5},
        "reaction_time_s": {"type": "number", "exclusiveMinimum": 0, "maximum": 5},
        "stopping_time_s": {"type": "number", "minimum": 0, "maximum": 5},
        "stopping_distance_m": {"type": "number", "minimum": 0, "maximum": 5},
        "intrusion_m": {"type": "number", "minimum": 0, "maximum": 2},
        "human_uncertainty_m": {"type": "number", "minimum": 0, "maximum": 2},
        "robot_uncertainty_m": {"type": "number", "minimum": 0, "maximum": 2},
        "warning_margin_m": {"type": "number", "exclusiveMinimum": 0, "maximum": 10},
        "min_speed_fraction": {"type": "number", "exclusiveMinimum": 0, "maximum": 1},
        "fraction_step": {"type": "number", "exclusiveMinimum": 0, "maximum": 1},
        "resume_margin_m": {"type": "number", "minimum": 0, "maximum": 5},
        "auto_resume": {"type": "boolean"},
        "max_keypoint_age_s": {"type": "number", "exclusiveMinimum": 0, "maximum": 10},
        "when_unobserved": {"enum": ["stop", "full_speed"]},
        "tool": {"type": "object", "additionalProperties": false, "required": ["length_m", "radius_m"],
                 "properties": {"length_m": {"type": "number", "minimum": 0, "maximum": 1},
                                "radius_m": {"type": "number", "minimum": 0, "maximum": 0.5}}}
      }
    },
    "port": {"type": "integer", "minimum": 1, "maximum": 65535},
    "byte": {"type": "integer", "minimum": 0, "maximum": 255},
    "seconds": {"type": "number", "exclusiveMinimum": 0, "maximum": 60},
    "positive": {"type": "number", "exclusiveMinimum": 0},
    "six": {"type": "array", "items": {"type": "number"}, "minItems": 6, "maxItems": 6},
    "three": {"type": "array", "items": {"type": "number"}, "minItems": 3, "maxItems": 3},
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
        "stop_deceleration": {"type": "number", "minimum": 0.1, "maximum": 40},
        "gripper_speed": {"$ref": "#/definitions/byte"}, "gripper_force": {"$ref": "#/definitions/byte"},
        "connect_timeout_s": {"$ref": "#/definitions/seconds"}, "reconnect_interval_s": {"$ref": "#/definitions/seconds"},
        "stream_timeout_s": {"$ref": "#/definitions/seconds"}, "reply_timeout_s": {"$ref": "#/definitions/seconds"},
        "speedj_hold_s": {"description": "teleoperation: each speedj holds this long unless the next replaces it (the controller stops a stream that stops)",
                          "type": "number", "exclusiveMinimum": 0, "maximum": 1},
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
  double motion_timeout_factor = 3.0, motion_timeout_margin_s = 5.0;
  std::optional<aura::action::UrConfig> ur;  // set: the real controller instead of the twin
  std::string initial_position;
  bool live_thread = false;
  double evidence_rate_hz = 5.0;
  std::string event_log;
  std::string programs = "programs";
  std::string named_positions;
  std::optional<nlohmann::json> separation;  // the "separation" block (separation_guard.hpp reads it)
  aura::action::MotionGuardOptions planning;  // used when the task has a collision scene
  aura::action::TeleopLimits teleop;          // the "teleop" block (teleop_session.hpp)
};

Config read_config(std::string_view text);

}  // namespace prog
