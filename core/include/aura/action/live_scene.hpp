// aura/action/live_scene.hpp -- the objects the world model places somewhere, as collision
// volumes at run time (docs/robot.md, "The live scene"; issue #20).
//
// A program is checked at skill start against the static scene (collision_scene.hpp) plus
// the live objects: every object whose world-model `location` is a region id (not the
// robot, a person, or unknown) and whose geometry and place are known, except the objects
// the skill acts on (its parameters' values, or named in its effects/preconditions) and
// those collision_scene.json does not want ("live_objects": false).
//
// Geometry of an object (the first that knows it):
//   1. collision_scene.json "objects": {"<id>": {"size_m": [x, y, z]} (a box) or
//      {"radius_m": r, "height_m": h} (an upright cylinder), optional "places":
//      {"<region>": [x, y, z]} (the centre of the object's base on that region)};
//   2. with collision_scene.json "live_objects_from_twin": true, twin.json "objects" (shape
//      circle -> cylinder of diameter size_m[0], box -> box of size_m) with the height
//      "live_objects_height_m" gives (default kDefaultObjectHeight): the twin is flat, and an
//      invented height would make a tool that works on an object (a roller on the mold, a
//      lid on the kettle) collide with it, so this is not the default;
//   3. otherwise none: the object is not an obstacle, and its id is in LiveObjects::unsized
//      (the caller logs it).
// Place of an object at region R (the first that knows it): the entry's "places"[R];
// twin.json's slots[R] of that object (x, y) on R's surface; the centre of R's surface.
// R's surface is the top of the static scene's box named R (the derived slab of a twin
// region, or a box of collision_scene.json); a region with no such box and no explicit
// place leaves the object out, with a note.
// A plain value, pure functions; not a certified safety function.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "aura/action/collision.hpp"

namespace aura::action {

inline constexpr double kDefaultObjectHeight = 0.15;  // m, twin objects

struct LiveObjectShape {
  bool cylinder = false;
  Eigen::Vector3d size = Eigen::Vector3d::Zero();  // box: full sides; cylinder: (2r, 2r, height)
  std::map<std::string, Eigen::Vector3d> places;  // region -> base centre (explicit)
  std::map<std::string, Eigen::Vector2d> slots;   // region -> x, y (twin.json)
  std::string source;                             // "collision_scene.json", "twin.json"
};

struct LiveSceneSpec {
  bool enabled = true;                              // collision_scene.json "live_objects"
  std::map<std::string, LiveObjectShape> objects;   // by object id
  // Region -> (centre x, centre y, top z) from the static scene's box of that name.
  std::map<std::string, Eigen::Vector3d> surfaces;
};

struct LiveObjects {
  std::vector<SceneBox> boxes;
  std::vector<SceneCylinder> cylinders;
  std::vector<std::string> notes;    // placed objects left out, and why
  std::vector<std::string> unsized;  // placed objects with no geometry: not obstacles

  bool empty() const { return boxes.empty() && cylinders.empty(); }
  // "bottle (cylinder r 0.035 h 0.25 at bench [-0.6, 0.1, 0.0])" for each volume.
  std::string describe() const;
};

// Reads DIR/collision_scene.json's "objects", "live_objects", "live_objects_from_twin",
// "live_objects_height_m" and
// DIR/twin.json's objects; `scene` is the static scene (the region surfaces). Throws
// DiagnosticError for a malformed entry (file, pointer, what was expected).
LiveSceneSpec load_live_scene_spec(const std::filesystem::path& task_dir, const CollisionScene& scene);

// The volumes of the world snapshot's objects (`world["objects"][id]["location"]`), except
// `skip`. Objects already named in `scene` (a static object of that name) are left out.
LiveObjects place_world_objects(const LiveSceneSpec& spec, const nlohmann::json& world, const std::set<std::string>& skip,
                                const CollisionScene& scene);

// The object ids a skill acts on: the string values of `parameters` and every "<id>." prefix
// in the text of `definition`'s "effects" and "preconditions" that names an object of `world`.
std::set<std::string> objects_of_skill(const nlohmann::json& definition, const nlohmann::json& parameters,
                                       const nlohmann::json& world);

// `scene` with `live` added.
CollisionScene with_live_objects(CollisionScene scene, const LiveObjects& live);

}  // namespace aura::action
