// aura/twin/robot.hpp -- the twin's own UR5: the task's .prog programs on a SimulatedUr5.
//
// The twin runs a skill's program itself (the same file, parameters and simulator the prog
// executor uses), so the arm it draws moves as the executed program moves the real one.
// Time is the twin's media time: advance_to(t) brings the arm and the program to t in the
// simulator's control periods. Deterministic: same starts at the same times => same states.
// points() is the arm's chain (base, shoulder, elbow, wrists, flange) in the base frame from
// forward kinematics, for projection into the top-down image. A joint move that collides
// with the task's collision scene and may be planned takes the OMPL path the executor's arm
// takes (robot_planning.hpp); planned_path() is its fingertip polyline while the run lasts.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include "aura/action/interpreter.hpp"
#include "aura/action/named_positions.hpp"
#include "aura/action/sim_robot.hpp"
#include "aura/task/task.hpp"

namespace aura::twin {

namespace detail {
class TwinPlanning;
}

// The arm's joint origins in the base frame (standard DH), base first, flange last.
std::array<Eigen::Vector3d, 7> arm_points(const action::Joints& q);

class TwinRobot {
 public:
  explicit TwinRobot(const task::Task& task);
  ~TwinRobot();

  // Starts `skill` (its program with its bound parameters, `parameters` over them) at media
  // time t. Throws std::runtime_error when the program does not load. The task's
  // named_positions.json is read again first when it changed (a teach-in during the run).
  void start(const std::string& skill, const nlohmann::json& parameters, double t);
  void stop();  // ends the current run at once (cancelled)
  void advance_to(double t);

  bool busy() const;
  const std::string& skill() const { return skill_; }  // the current (or last) skill
  // The last run ended since the previous call: its skill and whether it succeeded.
  std::optional<std::pair<std::string, bool>> take_finished();

  const action::RobotState& state() const { return robot_->state(); }
  bool gripper_closed() const { return state().gripper > 0.5; }
  Eigen::Vector3d flange() const;
  // The fingertip points of the current run's last planned move (base frame); empty when
  // the run planned nothing or no run is going.
  const std::vector<Eigen::Vector3d>& planned_path() const;

  // How long `skill` (with `parameters`) takes from the home pose (simulated once, then remembered).
  double duration_of(const std::string& skill, const nlohmann::json& parameters = nlohmann::json::object());

 private:
  action::Program load(const std::string& skill, const nlohmann::json& parameters) const;

  void refresh_positions();

  const task::Task& task_;
  action::NamedPositions positions_;
  std::optional<std::filesystem::file_time_type> positions_time_;  // of the file positions_ came from
  std::unique_ptr<action::SimulatedUr5> robot_;
  std::unique_ptr<detail::TwinPlanning> planning_;
  std::unique_ptr<action::Interpreter> interpreter_;
  std::string skill_;
  bool reported_ = true;
  std::optional<std::pair<std::string, bool>> finished_;
  std::map<std::string, double> durations_;
};

}  // namespace aura::twin
