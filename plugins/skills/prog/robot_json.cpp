#include "robot_json.hpp"

#include <aura/plugin.h>

namespace prog {

using nlohmann::json;
namespace act = aura::action;

json joints_json(const act::Joints& q) {
  json a = json::array();
  for (int i = 0; i < 6; ++i) a.push_back(q[i]);
  return a;
}

void add_program_state(json& robot, const act::Interpreter& interpreter, std::uint64_t run, const std::string& skill) {
  robot["run"] = run;
  robot["skill"] = skill;
  robot["program_state"] = act::to_string(interpreter.state());
  const act::Step* step = act::is_terminal(interpreter.state()) ? nullptr : interpreter.current_step();
  robot["program"] = step ? json(step->program) : json(nullptr);
  robot["instruction"] = step ? json(step->text) : json(nullptr);
  robot["line"] = step ? json(step->line) : json(nullptr);
}

json pose_json(const act::Pose& p) {
  return json{{"position", {p.position.x(), p.position.y(), p.position.z()}},
              {"orientation", {p.orientation.w(), p.orientation.x(), p.orientation.y(), p.orientation.z()}}};
}

json robot_state_json(const act::RobotState& s) {
  return json{{"joints", joints_json(s.joints)}, {"tcp", pose_json(act::to_pose(act::ur5::forward(s.joints)))},
              {"gripper", s.gripper}, {"compliant", s.compliant}, {"moving", s.moving || s.gripper_moving},
              {"available", s.available}};
}

json event_line(const act::ProgramEvent& e, std::uint64_t run, const std::string& skill) {
  json line{{"run", run}, {"skill", skill}, {"program", e.program}, {"file", e.file},
            {"line", e.line}, {"instruction", e.instruction}, {"start", e.start_s}, {"end", e.end_s},
            {"result", e.result}};
  if (!e.path.empty()) {
    line["path"] = json::array();
    for (const auto& q : e.path) line["path"].push_back(joints_json(q));
  }
  return line;
}

std::int32_t run_state(act::RunState s) {
  switch (s) {
    case act::RunState::running:
    case act::RunState::paused: return AURA_RUN_RUNNING;
    case act::RunState::succeeded: return AURA_RUN_SUCCEEDED;
    case act::RunState::stopped: return AURA_RUN_CANCELLED;
    case act::RunState::failed:
    case act::RunState::interrupted: return AURA_RUN_FAILED;
  }
  return AURA_RUN_FAILED;
}

}  // namespace prog
