#include "teleop_control.hpp"

#include <spdlog/spdlog.h>

namespace aura::runtime {

namespace {

using nlohmann::json;

CommandResult refusal(std::string code, std::string message) {
  spdlog::warn("teleoperation refused ({}): {}", code, message);
  return {false, std::move(code), std::move(message)};
}

}  // namespace

TeleopControl::TeleopControl(const task::Task& task, const std::vector<plugin::SkillExecutorInstance*>& executors,
                             world::WorldModel& world, RunOutputs& outputs)
    : task_(task), world_(world), outputs_(outputs) {
  for (auto* executor : executors) {
    if (executor->plugin().name != "prog") continue;
    executor_ = executor;
    break;
  }
}

CommandResult TeleopControl::carry_out(const Teleop& request, double t, SkillDispatcher& dispatcher, SkillLedger& ledger,
                                       const std::optional<std::string>& safety, const std::optional<std::string>& latched) {
  sync(dispatcher, t);  // a stop earlier in this cycle may have ended the run
  switch (request.kind) {
    case Teleop::Kind::start: return start(request, t, dispatcher, ledger, safety, latched);
    case Teleop::Kind::end: {
      const std::uint64_t run = run_.load();
      if (run == 0) return refusal("not_teleop", "teleoperation is not on");
      try {
        (void)executor_->maintain({{"action", "teleop_end"}, {"run", run}});
      } catch (const std::exception& e) {
        return refusal("error", std::string("ending teleoperation failed: ") + e.what());
      }
      if (auto done = dispatcher.poll(t)) {  // the executor ended the run: the robot is free in this cycle
        ledger.finished(*done, t);
        finished(*done, t);
      }
      return {true, "ok", "teleoperation ended (run " + std::to_string(run) + ")", {{"run", run}}};
    }
    case Teleop::Kind::label_start: return label_start(request, t);
    case Teleop::Kind::label_end: return label_end(request, t, "operator");
    case Teleop::Kind::label_toggle: {
      if (open_) return label_end(request, t, "operator");
      if (last_skill_.empty())
        return refusal("no_label", "no label to repeat yet: start the first one with its skill (/label SKILL on --stdin, "
                                   "POST /api/teleop/label)");
      Teleop again = request;
      again.skill = last_skill_;
      return label_start(again, t);
    }
  }
  return refusal("error", "unknown teleoperation request");
}

CommandResult TeleopControl::start(const Teleop& request, double t, SkillDispatcher& dispatcher, SkillLedger& ledger,
                                   const std::optional<std::string>& safety, const std::optional<std::string>& latched) {
  if (!executor_)
    return refusal("not_supported", "not supported: the task has no skill executor of the prog plugin to teleoperate");
  if (run_.load() != 0) return refusal("robot_busy", "teleoperation is already on (run " + std::to_string(run_.load()) + ")");
  if (safety) return refusal("safety", "teleoperation refused: " + *safety);
  if (latched)
    return refusal("stop_latched", "teleoperation refused: " + *latched +
                                       " holds the robot until the operator recovers it (POST /api/robot/recover)");
  if (dispatcher.busy()) {
    const std::string skill = dispatcher.current()->skill;
    if (!request.cancel_running)
      return refusal("robot_busy", "teleoperation refused: the robot is running '" + skill +
                                       "'; wait for it to finish, or ask with \"cancel_running\": true to cancel it first");
    if (auto cancelled = dispatcher.cancel(t, "cancelled for teleoperation")) ledger.finished(*cancelled, t);
    spdlog::info("teleoperation: '{}' cancelled first, as asked", skill);
  }
  try {
    const SkillRun& run = dispatcher.start_teleop(*executor_, t);
    ledger.motion_started(run, t);
    run_.store(run.run);
  } catch (const plugin::PluginCallError& e) {
    return refusal(e.status() == AURA_BUSY ? "robot_unavailable" : "error", std::string("teleoperation refused: ") + e.what());
  } catch (const std::exception& e) {
    return refusal("robot_busy", e.what());
  }
  session_start_ = t;
  session_origin_ = request.origin;
  spdlog::info("teleoperation on (run {}, {}): the arm follows the operator's device", run_.load(), request.origin);
  publish({{"type", "teleop_started"}, {"run", run_.load()}, {"origin", request.origin}}, t);
  return {true, "ok", "teleoperation on (run " + std::to_string(run_.load()) + ")", {{"run", run_.load()}}};
}

void TeleopControl::finished(const SkillRun& run, double t) {
  if (run_.load() == 0 || run.run != run_.load() || run.skill != kTeleopRunLabel) return;
  run_.store(0);
  sessions_.push_back({{"run", run.run},
                       {"start", session_start_.value_or(run.start_t)},
                       {"end", t},
                       {"origin", session_origin_},
                       {"state", run_state_name(run.state)},
                       {"message", run.message}});
  session_start_.reset();
  spdlog::info("teleoperation off (run {} {}: {})", run.run, run_state_name(run.state), run.message);
  publish({{"type", "teleop_ended"}, {"run", run.run}, {"state", run_state_name(run.state)}, {"message", run.message}}, t);
}

void TeleopControl::sync(const SkillDispatcher& dispatcher, double t) {
  const std::uint64_t run = run_.load();
  if (run == 0 || (dispatcher.current() && dispatcher.current()->run == run)) return;
  for (auto it = dispatcher.finished().rbegin(); it != dispatcher.finished().rend(); ++it)
    if (it->run == run && it->skill == kTeleopRunLabel) return finished(*it, t);
}

CommandResult TeleopControl::input(const TeleopMotion& motion) {
  const std::uint64_t run = run_.load();
  if (!executor_ || run == 0) return {false, "not_teleop", "teleoperation is not on: start it first (POST /api/teleop/start)"};
  json request = {{"action", "teleop_input"}, {"run", run}, {"twist", motion.twist}, {"deadman", motion.deadman}};
  if (motion.gripper) request["gripper"] = *motion.gripper;
  try {
    const std::optional<json> answer = executor_->maintain(request);
    return {true, "ok", "", answer ? json{{"run", run}, {"moving", answer->value("moving", false)}} : json{{"run", run}}};
  } catch (const plugin::PluginCallError& e) {
    if (e.status() == AURA_BUSY) return {false, "not_teleop", e.what()};  // the run ended meanwhile (a stop)
    if (e.status() == AURA_INVALID_ARGUMENT) return {false, "malformed_input", e.what()};
    return {false, "error", e.what()};
  }
}

CommandResult TeleopControl::label_start(const Teleop& request, double t) {
  if (!task_.find_skill(request.skill))
    return refusal("unknown_skill", "no skill '" + request.skill + "' in this task: a label names the task's skill");
  if (open_)
    return refusal("label_open", "the intervention '" + open_->skill + "' (since t=" + std::to_string(open_->start) +
                                     ") is open: end it first");
  open_ = Label{request.skill, request.origin, t};
  last_skill_ = request.skill;
  spdlog::info("intervention label: '{}' starts at t={:.3f} ({})", request.skill, t, request.origin);
  publish({{"type", "intervention_label_start"}, {"skill", request.skill}, {"origin", request.origin}}, t);
  return {true, "ok", "intervention '" + request.skill + "' starts", {{"skill", request.skill}, {"start", t}}};
}

CommandResult TeleopControl::label_end(const Teleop& request, double t, const std::string& closed_by) {
  if (!open_) return refusal("no_label", "no intervention label is open");
  if (!request.skill.empty() && request.skill != open_->skill)
    return refusal("label_open", "the open intervention is '" + open_->skill + "', not '" + request.skill + "'");
  const Label label = *open_;
  open_.reset();
  interventions_.push_back(
      {{"skill", label.skill}, {"start", label.start}, {"end", t}, {"origin", label.origin}, {"closed_by", closed_by}});
  spdlog::info("intervention label: '{}' ends at t={:.3f} ({:.1f} s)", label.skill, t, t - label.start);
  publish({{"type", "intervention_label_end"}, {"skill", label.skill}, {"origin", request.origin}, {"start", label.start}}, t);
  return {true, "ok", "intervention '" + label.skill + "' ends", {{"skill", label.skill}, {"start", label.start}, {"end", t}}};
}

void TeleopControl::finish(double t) {
  if (open_) (void)label_end(Teleop{Teleop::Kind::label_end, "", false, "runtime"}, t, "run end");
}

void TeleopControl::publish(json event, double t) {
  json state = {{"active", run_.load() != 0},
                {"run", run_.load() != 0 ? json(run_.load()) : json(nullptr)},
                {"label", open_ ? json{{"skill", open_->skill}, {"start", open_->start}} : json(nullptr)},
                {"interventions", interventions_.size()}};
  apply_runtime_patch(world_, outputs_, {{"events", json::array({std::move(event)})}, {"extensions", {{"teleop", state}}}}, t);
}

json TeleopControl::summary() const { return {{"sessions", sessions_}, {"interventions", interventions_}}; }

}  // namespace aura::runtime
