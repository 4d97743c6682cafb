// aura/action/task_motion_check.hpp -- a task's motion checker: its collision scene
// (collision_scene.hpp) and named positions, built once, checking programs as check_motions
// does. Used by `aura-host --check` and `--check-program` (no start configuration: each
// program's first motion is checked at its target only) and by the prog skill executor
// before a skill moves the robot (start = the arm's joints now, the gripper as it is, so a
// held object is attached). set_live_objects() rebuilds the checker from the static scene
// plus the objects the world model places (live_scene.hpp), for one skill's check and run.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "aura/action/collision_scene.hpp"
#include "aura/action/live_scene.hpp"
#include "aura/action/motion_check.hpp"

namespace aura::action {

class TaskMotionChecker {
 public:
  // Throws DiagnosticError for a malformed collision_scene.json or twin.json. Without
  // either, the scene is empty: self collision and limits are still checked.
  TaskMotionChecker(const std::filesystem::path& task_dir, const NamedPositions& positions,
                    MotionCheckOptions options = {});

  MotionCheckResult check(const Program& program, const std::optional<Joints>& start = std::nullopt,
                          double gripper = 0.0);
  // check_named_positions against this scene, at `file`.
  std::vector<Diagnostic> check_positions(const std::string& file) const;

  const std::string& source() const { return source_; }  // "none" without a scene
  CollisionChecker& checker() { return checker_; }
  const MotionCheckOptions& options() const { return options_; }

  // The static scene plus `live` (nothing: the static scene alone); the held object is
  // released (check() and the executor attach it as the gripper is).
  void set_live_objects(const LiveObjects& live);
  const CollisionScene& static_scene() const { return static_scene_; }
  const LiveSceneSpec& live_spec() const { return live_spec_; }

 private:
  const NamedPositions& positions_;
  MotionCheckOptions options_;
  std::string source_;
  CollisionScene static_scene_;
  CollisionOptions scene_options_;
  LiveSceneSpec live_spec_;
  CollisionChecker checker_;
};

}  // namespace aura::action
