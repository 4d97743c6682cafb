#include "aura/action/task_motion_check.hpp"

namespace aura::action {

namespace {

TaskCollisionScene scene_of(const std::filesystem::path& task_dir, const NamedPositions& positions) {
  if (auto scene = load_task_collision_scene(task_dir, positions)) return std::move(*scene);
  TaskCollisionScene none;
  none.source = "none";
  return none;
}

}  // namespace

TaskMotionChecker::TaskMotionChecker(const std::filesystem::path& task_dir, const NamedPositions& positions,
                                     MotionCheckOptions options)
    : positions_(positions), options_(std::move(options)), checker_(CollisionScene{}) {
  TaskCollisionScene scene = scene_of(task_dir, positions);
  source_ = std::move(scene.source);
  if (!options_.held_when_closed) options_.held_when_closed = scene.held_when_closed;
  static_scene_ = scene.scene;
  scene_options_ = scene.options;
  live_spec_ = load_live_scene_spec(task_dir, static_scene_);
  checker_ = CollisionChecker(std::move(scene.scene), scene.options);
}

void TaskMotionChecker::set_live_objects(const LiveObjects& live) {
  checker_ = CollisionChecker(with_live_objects(static_scene_, live), scene_options_);
}

MotionCheckResult TaskMotionChecker::check(const Program& program, const std::optional<Joints>& start, double gripper) {
  MotionCheckOptions o = options_;
  o.start = start;
  o.start_gripper = gripper;
  return check_motions(program, positions_, checker_, o);
}

std::vector<Diagnostic> TaskMotionChecker::check_positions(const std::string& file) const {
  return check_named_positions(positions_, checker_, file, options_.limits);
}

}  // namespace aura::action
