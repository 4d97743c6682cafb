#include "robot_control.hpp"

#include <charconv>

#include <spdlog/spdlog.h>

namespace aura::runtime {

namespace {

std::string number(double value) {
  char buffer[32];
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, value);  // shortest text that reads back exactly
  return ec == std::errc() ? std::string(buffer, end) : std::string("nan");
}

std::string list(const std::vector<double>& values, std::size_t from, std::size_t count) {
  std::string out = "[";
  for (std::size_t i = from; i < from + count && i < values.size(); ++i) out += (i == from ? "" : ", ") + number(values[i]);
  return out + "]";
}

std::string gripper_line(double closure) {
  if (closure == 0.0) return "opengripper";
  if (closure == 1.0) return "closegripper";
  return "gripper(" + number(closure) + ")";
}

CommandResult refusal(std::string code, std::string message) {
  spdlog::warn("robot command refused ({}): {}", code, message);
  return {false, std::move(code), std::move(message)};
}

}  // namespace

std::vector<std::string> robot_program(const RobotCommand& c) {
  std::vector<std::string> lines;
  if (c.kind == RobotCommand::Kind::teach) return lines;
  lines.push_back("# " + describe(c) + ": an operator's robot command (External Control API)");
  if (c.speed) lines.push_back("set_speed(" + number(*c.speed) + ")");
  switch (c.kind) {
    case RobotCommand::Kind::move_to_position: lines.push_back((c.linear ? "movel(" : "movej(") + c.name + ")"); break;
    case RobotCommand::Kind::move_to_pose: lines.push_back("movel(" + list(c.values, 0, 3) + ", " + list(c.values, 3, 4) + ")"); break;
    case RobotCommand::Kind::move_to_joints: lines.push_back("movej(" + list(c.values, 0, 6) + ")"); break;
    case RobotCommand::Kind::gripper: lines.push_back(gripper_line(c.values.empty() ? 0.0 : c.values[0])); break;
    case RobotCommand::Kind::teach: break;
  }
  return lines;
}

std::string describe(const RobotCommand& c) {
  switch (c.kind) {
    case RobotCommand::Kind::move_to_position: return "move_to_position(" + c.name + (c.linear ? ", linear)" : ")");
    case RobotCommand::Kind::move_to_pose: return "move_to_pose(" + list(c.values, 0, 3) + ", " + list(c.values, 3, 4) + ")";
    case RobotCommand::Kind::move_to_joints: return "move_to_joints(" + list(c.values, 0, 6) + ")";
    case RobotCommand::Kind::gripper: return "gripper(" + number(c.values.empty() ? 0.0 : c.values[0]) + ")";
    case RobotCommand::Kind::teach: return "teach(" + c.name + ")";
  }
  return "?";
}

RobotControl::RobotControl(const std::vector<plugin::SkillExecutorInstance*>& executors, bool live) : live_(live) {
  for (auto* executor : executors) {
    if (executor->plugin().name != "prog") continue;
    executor_ = executor;
    break;
  }
}

void RobotControl::tick(double t, bool idle) {
  if (!executor_ || !live_ || !idle || (last_tick_ && t - *last_tick_ < 1.0)) return;
  last_tick_ = t;
  try {
    (void)executor_->maintain({{"action", "robot_state"}});
  } catch (const std::exception& e) {
    if (!tick_failed_) spdlog::warn("robot telemetry: asking '{}' for its state failed: {}", executor_->name(), e.what());
    tick_failed_ = true;
  }
}

void RobotControl::latch(const std::string& origin, const std::string& reason) {
  std::lock_guard lock(mutex_);
  if (latched_.empty()) latched_ = "a stop (" + origin + ": " + reason + ")";
}

void RobotControl::release() {
  std::lock_guard lock(mutex_);
  latched_.clear();
}

std::optional<std::string> RobotControl::latched() const {
  std::lock_guard lock(mutex_);
  if (latched_.empty()) return std::nullopt;
  return latched_;
}

CommandResult RobotControl::carry_out(const RobotCommand& c, double t, SkillDispatcher& dispatcher, SkillLedger& ledger,
                                      const std::optional<std::string>& safety) {
  if (!executor_)
    return refusal("not_supported", "not supported: the task has no skill executor of the prog plugin to run robot commands on");
  const bool moves = c.kind != RobotCommand::Kind::teach;
  if (moves && safety) return refusal("safety", describe(c) + " refused: " + *safety);
  if (moves) {
    if (auto held = latched())
      return refusal("stop_latched", describe(c) + " refused: " + *held +
                                         " holds robot commands until the operator recovers the robot (POST /api/robot/recover)");
  }
  // A teach-in may come while the operator teleoperates: it saves where they brought the arm.
  const bool teleoperated = dispatcher.busy() && dispatcher.current()->skill == kTeleopRunLabel;
  if (dispatcher.busy() && (moves || !teleoperated))
    return refusal("robot_busy", describe(c) + " refused: the robot is running '" + dispatcher.current()->skill + "'");
  return moves ? move(c, t, dispatcher, ledger) : teach(c);
}

CommandResult RobotControl::move(const RobotCommand& c, double t, SkillDispatcher& dispatcher, SkillLedger& ledger) {
  const std::string label = "operator:" + describe(c);
  const std::vector<std::string> lines = robot_program(c);
  try {
    const SkillRun& run = dispatcher.start_program(*executor_, label, lines, t);
    ledger.motion_started(run, t);
    spdlog::info("{} started as run {} on '{}'", label, run.run, executor_->name());
    return {true, "ok", "started " + label + " (run " + std::to_string(run.run) + ")",
            {{"run", run.run}, {"command", label}, {"program", lines}}};
  } catch (const plugin::PluginCallError& e) {
    if (e.status() == AURA_INVALID_ARGUMENT) return refusal("motion_refused", label + " refused before the robot moved: " + e.what());
    if (e.status() == AURA_BUSY) return refusal("robot_unavailable", label + " refused: " + e.what());
    return refusal("error", label + ": " + e.what());
  } catch (const std::exception& e) {
    return refusal("robot_busy", e.what());
  }
}

CommandResult RobotControl::teach(const RobotCommand& c) {
  nlohmann::json request = {{"action", "teach"}, {"name", c.name}, {"replace", c.replace}};
  if (!c.description.empty()) request["description"] = c.description;
  std::optional<nlohmann::json> answer;
  try {
    answer = executor_->maintain(request);
  } catch (const plugin::PluginCallError& e) {
    if (e.status() == AURA_BUSY) return refusal("robot_busy", e.what());
    if (e.status() == AURA_NOT_SUPPORTED) return refusal("not_supported", e.what());
    if (e.status() == AURA_INVALID_ARGUMENT) return refusal("position_refused", e.what());
    return refusal("error", e.what());
  }
  if (!answer) return refusal("not_supported", "not supported: executor '" + executor_->name() + "' offers no maintenance (ABI 1.3)");
  const std::string message = answer->value("message", std::string("taught '" + c.name + "'"));
  if (!answer->value("saved", false)) {
    const std::string why = answer->value("refused", std::string());
    return refusal(why == "duplicate" ? "duplicate_position" : "position_refused", message);
  }
  spdlog::info("teach-in: {}", message);
  return {true, "ok", message, *answer};
}

}  // namespace aura::runtime
