#include "aura/twin/robot.hpp"

#include <cmath>
#include <stdexcept>

#include "aura/action/program.hpp"
#include "aura/task/skill_resolver.hpp"
#include "robot_planning.hpp"

namespace aura::twin {

namespace {

std::int64_t to_ns(double t) { return static_cast<std::int64_t>(std::llround(t * 1e9)); }

}  // namespace

std::array<Eigen::Vector3d, 7> arm_points(const action::Joints& q) {
  using namespace action::ur5;
  const double a[6] = {0, a2, a3, 0, 0, 0};
  const double d[6] = {d1, 0, 0, d4, d5, d6};
  const double alpha[6] = {M_PI / 2, 0, 0, M_PI / 2, -M_PI / 2, 0};
  std::array<Eigen::Vector3d, 7> points;
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  points[0] = t.translation();
  for (int i = 0; i < 6; ++i) {
    Eigen::Isometry3d link = Eigen::Isometry3d::Identity();
    link.rotate(Eigen::AngleAxisd(q[i], Eigen::Vector3d::UnitZ()));
    link.translate(Eigen::Vector3d(a[i], 0, d[i]));
    link.rotate(Eigen::AngleAxisd(alpha[i], Eigen::Vector3d::UnitX()));
    t = t * link;
    points[static_cast<std::size_t>(i) + 1] = t.translation();
  }
  return points;
}

TwinRobot::TwinRobot(const task::Task& task)
    : task_(task), robot_(std::make_unique<action::SimulatedUr5>(action::SimConfig{}, 0)) {
  if (!task.files.named_positions.empty() && std::filesystem::exists(task.files.named_positions)) {
    positions_time_ = std::filesystem::last_write_time(task.files.named_positions);
    positions_ = action::NamedPositions::load(task.files.named_positions);
  }
  planning_ = std::make_unique<detail::TwinPlanning>(task, positions_);
}

TwinRobot::~TwinRobot() = default;

void TwinRobot::refresh_positions() {
  if (task_.files.named_positions.empty()) return;
  std::error_code ec;
  const auto time = std::filesystem::last_write_time(task_.files.named_positions, ec);
  if (ec || time == positions_time_) return;
  positions_ = action::NamedPositions::load(task_.files.named_positions);  // throws naming the problem
  positions_time_ = time;
}

action::Program TwinRobot::load(const std::string& skill, const nlohmann::json& parameters) const {
  // The program and the parameters as the skill resolver gives them; the call's win.
  const task::Skill* found = task_.find_skill(skill);
  if (!found || !found->program) throw std::runtime_error("twin robot: skill '" + skill + "' has no program");
  std::map<std::string, std::string> bound = action::parameters_from_json(task::resolve_instance(task_, *found).parameters());
  if (parameters.is_object())
    for (auto& [k, v] : action::parameters_from_json(parameters)) bound[k] = v;
  action::ParseOptions options;
  options.positions = &positions_;
  options.parameters = bound;
  auto parsed = action::load_program(task_.dir / *found->program, options);
  if (!parsed.ok()) throw std::runtime_error("twin robot: skill '" + skill + "': the program is refused:\n" + join_diagnostics(parsed.diagnostics, "  "));
  return std::move(*parsed.program);
}

void TwinRobot::start(const std::string& skill, const nlohmann::json& parameters, double t) {
  advance_to(t);
  refresh_positions();
  if (busy()) stop();
  action::InterpreterOptions options;
  options.joint_move = planning_->guard([this] { return gripper_closed(); });
  planning_->clear();
  interpreter_ = std::make_unique<action::Interpreter>(load(skill, parameters), *robot_, positions_, options);
  skill_ = skill;
  reported_ = false;
  interpreter_->advance_to(to_ns(t));
}

void TwinRobot::stop() {
  if (!interpreter_ || reported_) return;
  interpreter_->stop();
  finished_ = {skill_, false};
  reported_ = true;
}

void TwinRobot::advance_to(double t) {
  const std::int64_t ns = to_ns(t);
  if (interpreter_ && !reported_) {
    interpreter_->advance_to(ns);
    if (action::is_terminal(interpreter_->state())) {
      finished_ = {skill_, interpreter_->state() == action::RunState::succeeded};
      reported_ = true;
    }
  } else {
    robot_->sync(ns);
  }
}

bool TwinRobot::busy() const { return interpreter_ && !reported_; }

std::optional<std::pair<std::string, bool>> TwinRobot::take_finished() {
  auto out = std::move(finished_);
  finished_.reset();
  return out;
}

const std::vector<Eigen::Vector3d>& TwinRobot::planned_path() const {
  static const std::vector<Eigen::Vector3d> none;
  return busy() ? planning_->path() : none;
}

Eigen::Vector3d TwinRobot::flange() const { return arm_points(state().joints)[6]; }

double TwinRobot::duration_of(const std::string& skill, const nlohmann::json& parameters) {
  const std::string key = skill + parameters.dump();
  if (auto it = durations_.find(key); it != durations_.end()) return it->second;
  action::SimulatedUr5 robot(action::SimConfig{}, 0);
  action::Interpreter run(load(skill, parameters), robot, positions_);
  std::int64_t t = 0;
  constexpr std::int64_t kStep = 100'000'000, kLimit = 1'800'000'000'000;
  while (!action::is_terminal(run.state()) && t < kLimit) run.advance_to(t += kStep);
  const double seconds = static_cast<double>(t) * 1e-9;
  durations_[key] = seconds;
  return seconds;
}

}  // namespace aura::twin
