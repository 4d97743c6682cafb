// auraplug/sim_poses/pose_mapper.hpp -- object poses from a simulator to scene-graph evidence.
//
// A simulator (Isaac Sim over a bridge, or AURA's workspace twin) streams object poses;
// the mapper turns them into what the world model holds: each object's `location` (the
// smallest configured region whose box contains the object's x, y) and, for stacking
// tasks, `on_top_of` (the object it rests on, or "none"). Only changes are emitted.
//
// A pose message, on the wire or as a source event:
//   {"type": "object_poses", "t": 12.5, "poses": {"red_cuboid_1": {"position": [x, y, z]}}}
// Positions are metres in the robot base frame, the frame the region boxes use. An object
// outside every region (carried by the gripper) keeps its last location.
//
// Object attributes a simulator knows and a camera does not (the kettle's lid, whether it
// holds water) arrive the same way and become the same object fields:
//   {"type": "object_attributes", "t": 12.5, "attributes": {"kettle": {"lid": "open", "filled": true}}}
// Only the attributes the config lists are taken; each must be declared in the object's
// "attributes" of initial_scene.json and arrive with that value's type. A message may hold
// both "poses" and "attributes".
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace aura::sim_poses {

struct RegionBox {
  std::string id;
  double center_x = 0, center_y = 0;  // metres
  double size_x = 0, size_y = 0;      // metres, > 0
  bool contains(double x, double y) const;
  double area() const { return size_x * size_y; }
};

// The type of an attribute, fixed by its initial value in initial_scene.json.
enum class AttributeType { string, boolean, integer, number };

struct Config {
  std::vector<std::string> objects;  // the scene objects whose poses the simulator reports
  std::vector<RegionBox> regions;
  // object -> attribute -> type: the attributes taken from "attributes" messages
  std::map<std::string, std::map<std::string, AttributeType>> attributes;
  // every attribute the scene declares (object -> attribute -> type), to name a bad one
  std::map<std::string, std::map<std::string, AttributeType>> declared;
  bool stacking = false;             // also emit on_top_of
  double stack_xy_tolerance_m = 0.03;  // upper object's centre within this of the lower one's
  double stack_min_dz_m = 0.01;        // and at least this much higher
  std::string listen;                  // "HOST:PORT" to receive UDP datagrams; empty = source events only
};

// The plugin config's JSON Schema (validated by the host before create).
inline constexpr const char* kConfigSchema = R"({
  "type": "object",
  "additionalProperties": false,
  "properties": {
    "objects": {"type": "array", "minItems": 1, "items": {"type": "string", "minLength": 1}},
    "attributes": {
      "type": "object",
      "additionalProperties": {"type": "array", "minItems": 1, "items": {"type": "string", "minLength": 1}}
    },
    "regions": {
      "type": "object",
      "additionalProperties": {
        "type": "object", "additionalProperties": false, "required": ["center_m", "size_m"],
        "properties": {
          "center_m": {"type": "array", "minItems": 2, "maxItems": 2, "items": {"type": "number"}},
          "size_m": {"type": "array", "minItems": 2, "maxItems": 2, "items": {"type": "number", "exclusiveMinimum": 0}}
        }
      }
    },
    "stacking": {"type": "boolean"},
    "stack_xy_tolerance_m": {"type": "number", "exclusiveMinimum": 0},
    "stack_min_dz_m": {"type": "number", "minimum": 0},
    "listen": {"type": "string", "pattern": "^[0-9.]+:[0-9]+$"}
  }
})";

// Validates `config` (already schema-checked by the host) against the task's scene: every
// object and region must exist there, every listed attribute must be declared by its
// object; "objects" (with "regions") or "attributes" must be given. Throws
// std::invalid_argument listing every problem.
Config parse_config(const nlohmann::json& config, const nlohmann::json& task);

class PoseMapper {
 public:
  explicit PoseMapper(Config config);

  // Folds one message (poses, attributes or both). Returns the evidence patch of what
  // changed (nullopt when nothing did). Throws std::invalid_argument naming the field of a
  // malformed message, of an object or attribute the scene does not have, or of a value of
  // the wrong type; the message is then refused whole. Poses and attributes of scene
  // objects not in the config are ignored, as a simulator reports the whole scene.
  std::optional<nlohmann::json> update(const nlohmann::json& message);

  const std::map<std::string, std::string>& locations() const { return location_; }
  const std::map<std::string, std::map<std::string, nlohmann::json>>& attributes() const { return attribute_; }

 private:
  Config config_;
  std::map<std::string, std::map<std::string, nlohmann::json>> attribute_;
  std::map<std::string, std::string> location_;
  std::map<std::string, std::string> on_top_of_;
};

}  // namespace aura::sim_poses
