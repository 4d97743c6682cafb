// aura/action/collision_scene.hpp -- a task's collision scene (docs/configuration.md,
// "collision_scene.json"; docs/robot.md, "Collision checking").
//
// load_task_collision_scene(task_dir, positions) builds the scene every motion of the task
// is checked against:
//  - DIR/collision_scene.json when present: boxes, cylinders, planes, the tool, the held
//    object, allowed pairs, margin and resolution; "from_twin": true (the default) adds
//    what the twin's regions give as well;
//  - the twin's regions (DIR/twin.json "regions": centre and size on the table, metres in
//    the robot base frame) when the task has a twin: each region becomes a support slab
//    whose top lies `surface_gap_m` below the lowest fingertip of the named positions above
//    it (the twin is flat; the taught positions say where its surfaces are), and a floor
//    at the lowest surface (at most z = 0, the base's mounting plane) catches everything
//    between them;
//  - neither file: nullopt (nothing but self collision and limits to check).
// Every problem is reported as a Diagnostic (file, JSON pointer, what was expected) in one
// DiagnosticError. A plain value; not a certified safety function.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "aura/action/collision.hpp"
#include "aura/action/named_positions.hpp"
#include "aura/json/diagnostic.hpp"

namespace aura::action {

// A flat region of the workspace (a table, a shelf board, a zone): centre and size (m).
struct SupportRegion {
  std::string name;
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  Eigen::Vector2d size = Eigen::Vector2d::Zero();
};

struct DeriveOptions {
  double surface_gap = 0.02;      // m between the lowest fingertip above a region and its top
  double slab_thickness = 0.03;   // m
  double position_margin = 0.05;  // m: a position is above a region within this of its edge
};

struct TaskCollisionScene {
  CollisionScene scene;
  CollisionOptions options;
  // The volume attached when the gripper closes (scene.held stays empty until then).
  HeldObject held_when_closed;
  std::string source;  // where it came from, for reports ("collision_scene.json + twin.json regions")
};

// The slabs and floor plane for `regions` (see above). Positions without joints or pose
// above no region are ignored; a region no position is above gets the lowest surface.
std::vector<SceneBox> support_slabs(const std::vector<SupportRegion>& regions, const NamedPositions& positions,
                                    const ToolVolume& tool, const DeriveOptions& options = {});

// Reads DIR/twin.json's "regions" ({"id": {"center_m": [x, y], "size_m": [w, h]}}); nullopt
// when there is no twin.json. Throws DiagnosticError for a malformed one.
std::optional<std::vector<SupportRegion>> twin_regions(const std::filesystem::path& task_dir);

// Parses a collision_scene.json document; `derived` (the twin's slabs) is added when its
// "from_twin" is true. Throws DiagnosticError.
TaskCollisionScene collision_scene_from_json(const nlohmann::json& document, const std::string& file,
                                             const std::optional<std::vector<SupportRegion>>& regions,
                                             const NamedPositions& positions);

std::optional<TaskCollisionScene> load_task_collision_scene(const std::filesystem::path& task_dir,
                                                            const NamedPositions& positions);

}  // namespace aura::action
