// auraplug/observed_progress/config.hpp -- the observed_progress monitor's config: the hand
// colour ranges, the zones (pixel centres of objects perception does not report), dwell and
// prior settings, and per DAG step its cues (the zones the hands visit), expected duration,
// completion condition on object locations and the state variables its completion sets.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "auraplug/observed_progress/hands.hpp"
#include "auraplug/support/task_model.hpp"

namespace aura::observed_progress {

struct Zone {
  std::optional<cv::Point2d> center_px;  // fallback when perception does not report the object
  std::optional<double> radius_px;
};

struct StepCues {
  std::vector<std::string> cues;                       // zones, the first one starts the step
  double expected_s = 0.0;                             // the prior; 0 = no prior
  std::map<std::string, std::string> done_when;        // object -> location
  nlohmann::json sets = nlohmann::json::object();      // state variables set on completion
};

struct ProgressConfig {
  HandConfig hands;
  std::map<std::string, Zone> zones;
  double radius_px = 16.0;
  double dwell_s = 0.5;
  double away_s = 0.5;
  double min_fraction = 0.5;  // of expected_s before a step may complete on a cue
  double world_every_s = 0.5;
  // Declared per-call latency (capabilities' latency_s) for `--offline latency`: with the
  // profile entry's `slow: true` each answer lands latency_s after its frame (a study's
  // latency axis, docs/evaluation.md). Unset: none declared.
  std::optional<double> latency_s;
  std::map<std::string, StepCues> steps;
  std::map<std::string, std::string> locations;  // state variable -> object (its location)
  std::string log = "intent.jsonl";
};

inline constexpr const char* kConfigSchema = R"schema({
  "type": "object",
  "additionalProperties": false,
  "required": ["hands", "steps"],
  "properties": {
    "hands": {
      "type": "object", "additionalProperties": false, "required": ["ranges"],
      "properties": {
        "ranges": {"type": "array", "minItems": 1, "items": {
          "type": "object", "additionalProperties": false, "required": ["lo", "hi"],
          "properties": {"lo": {"type": "array", "minItems": 3, "maxItems": 3, "items": {"type": "number", "minimum": 0, "maximum": 255}},
                         "hi": {"type": "array", "minItems": 3, "maxItems": 3, "items": {"type": "number", "minimum": 0, "maximum": 255}}}}},
        "min_area_px": {"type": "integer", "minimum": 1},
        "body_edge": {"enum": ["bottom", "top", "left", "right"]},
        "hand_offset_px": {"type": "number", "minimum": 0},
        "downscale": {"type": "integer", "minimum": 1, "maximum": 8},
        "max_hands": {"type": "integer", "minimum": 1, "maximum": 8}
      }
    },
    "zones": {"type": "object", "additionalProperties": {
      "type": "object", "additionalProperties": false,
      "properties": {"center_px": {"type": "array", "minItems": 2, "maxItems": 2, "items": {"type": "number"}},
                     "radius_px": {"type": "number", "exclusiveMinimum": 0}}}},
    "radius_px": {"type": "number", "exclusiveMinimum": 0},
    "dwell_s": {"type": "number", "minimum": 0},
    "away_s": {"type": "number", "minimum": 0},
    "min_fraction": {"type": "number", "minimum": 0, "maximum": 1},
    "world_every_s": {"type": "number", "minimum": 0},
    "latency_s": {"type": "number", "minimum": 0, "maximum": 3600},
    "steps": {"type": "object", "additionalProperties": {
      "type": "object", "additionalProperties": false,
      "properties": {"cues": {"type": "array", "items": {"type": "string", "minLength": 1}},
                     "expected_s": {"type": "number", "minimum": 0},
                     "done_when": {"type": "object", "additionalProperties": {"type": "string", "minLength": 1}},
                     "sets": {"type": "object"}}}},
    "locations": {"type": "object", "additionalProperties": {"type": "string", "minLength": 1}},
    "log": {"type": "string"}
  }
})schema";

// The config checked against the task: every step a DAG step, every cue a zone with a
// centre or an object of the scene (its position then comes from perception), every
// `sets` variable in the schema with a value of its type, every `locations` variable in
// the schema and object in the scene. Throws std::invalid_argument naming the field
// ("observed_progress config: /steps/add_resin/cues/0: ...").
ProgressConfig parse_config(const nlohmann::json& config, const support::TaskModel& task,
                            const nlohmann::json& scene_objects);

}  // namespace aura::observed_progress
