// aura/twin/twin.hpp -- the workspace twin: a scripted performer acting a task out in
// simulated time, the objects it and the robot move, and the robot's own arm.
//
// Time advances in ticks of 1/fps. Each advance():
//  1. the twin's robot runs to t; an object under the closing gripper (within 8 cm of the
//     flange) is picked up, one under the opening gripper is put down where it is (its
//     location becomes the region it lies in);
//  2. the performer finishes the activity that is due, then starts the next ready DAG step
//     (all depends_on completed) that the human does. A step whose `needs` are not at the
//     work region waits: while the robot carries one there, as long as that takes; else
//     `after_s`, then fetches it (policy fetch), asks once and fetches after another
//     `after_s` (ask), or keeps waiting (wait). A robot step (`by_skill`) is in progress
//     while its skill runs and completed when it succeeds; with `fallback_after_s` the
//     human does it after waiting that long for the robot. A step with `done_when` stays
//     in progress after the person's own part until every listed object is at its region
//     (the robot sorting the rest); with `fallback_after_s` the person carries the missing
//     ones after that long without an arrival;
//  3. a `step_state` event is emitted whenever a step status or state variable changed:
//     {"t", "type": "step_state", "steps": {id: completed|in_progress|pending}, "state": {...}}.
// Robot modes: expert (the twin makes the script's interventions itself, at their anchor
// step's start/end + offset: episode generation), follow (the host's robot: told through
// robot_started/robot_stopped), none. Jitter is drawn once per step from the seed, so a run
// is a pure function of (task, script, seed, robot commands).
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "aura/task/task.hpp"
#include "aura/twin/robot.hpp"
#include "aura/twin/script.hpp"

namespace aura::twin {

enum class RobotMode { expert, follow, none };

struct TwinOptions {
  std::optional<std::uint64_t> seed;  // default: the script's
  RobotMode robot = RobotMode::follow;
  std::optional<int> width, height;   // override the script's render config
  std::optional<double> fps;
};

struct ObjectState {
  std::string id;
  Vec2 position{};
  std::string location;  // a region id, "human", "robot" or "unknown"
};

struct SceneState {
  std::vector<ObjectState> objects;  // in the script's (sorted) order
  std::array<Vec2, 2> hands{};
  action::Joints joints = action::Joints::Zero();
  double gripper = 0.0;
  // The fingertip polyline (base frame) of the robot's planned move while its run lasts.
  std::vector<Eigen::Vector3d> planned_path;
};

class Twin {
 public:
  Twin(const task::Task& task, Script script, TwinOptions options = {});
  ~Twin();

  // Advances one tick (the first call is t = 0) and returns the events of that tick.
  std::vector<nlohmann::json> advance();
  double t() const;
  std::uint64_t ticks() const;
  double fps() const { return render_config().fps; }
  const RenderConfig& render_config() const;
  const Script& script() const;
  // The terminal steps are done and the tail has been rendered.
  bool finished() const;
  bool task_done() const;

  const SceneState& scene() const;
  const std::map<std::string, task::StepStatus>& steps() const;
  const nlohmann::json& state() const;
  // The object attributes the script's steps change, {object: {attribute: value}}: set by
  // a step's `attributes` when it completes and by the attribute effects of a robot skill
  // that succeeded. With emit_attributes, each change is emitted as
  // {"t", "type": "object_attributes", "attributes": {...every tracked attribute...}}.
  const nlohmann::json& attributes() const;

  // Follow mode: the host's robot started / ended a skill at media time t.
  void robot_started(const std::string& skill, const nlohmann::json& parameters, double t);
  void robot_stopped(double t);

  // The ground truth of the run so far (docs/evaluation.md's annotations.json): duration,
  // steps as acted out, state keyframes, and the expert's interventions (expert mode: the
  // runs the twin's robot made; otherwise each intervention at its anchor + offset, lasting
  // its program's simulated duration).
  nlohmann::json annotations() const;
  // One joints.jsonl row: {"t", "q": [6], "gripper"}.
  nlohmann::json joint_sample() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace aura::twin
