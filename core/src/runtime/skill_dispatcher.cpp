#include "aura/runtime/skill_dispatcher.hpp"

#include <algorithm>
#include <stdexcept>

#include <spdlog/spdlog.h>

namespace aura::runtime {

namespace {

nlohmann::json to_json(const task::Value& value) {
  return std::visit([](const auto& v) { return nlohmann::json(v); }, value);
}

// Whether an executor instance's served() covers `skill`; "executors" may name the
// instance or its plugin (or "*").
bool serves(const nlohmann::json& served, const std::string& instance, const std::string& plugin,
            const std::string& skill) {
  auto lists = [](const nlohmann::json& list, const std::string& id) {
    if (list.is_string()) return list.get<std::string>() == "*" || list.get<std::string>() == id;
    if (!list.is_array()) return false;
    return std::any_of(list.begin(), list.end(), [&](const nlohmann::json& e) {
      return e.is_string() && (e.get<std::string>() == "*" || e.get<std::string>() == id);
    });
  };
  if (!served.is_object()) return false;
  const bool executor_ok = !served.contains("executors") || lists(served["executors"], instance) ||
                           lists(served["executors"], plugin);
  const bool skill_ok = !served.contains("skills") || lists(served["skills"], skill);
  return executor_ok && skill_ok;
}

}  // namespace

const char* run_state_name(std::int32_t state) {
  switch (state) {
    case AURA_RUN_RUNNING: return "running";
    case AURA_RUN_SUCCEEDED: return "succeeded";
    case AURA_RUN_FAILED: return "failed";
    case AURA_RUN_CANCELLED: return "cancelled";
    default: return "unknown";
  }
}

SkillDispatcher::SkillDispatcher(const task::Task& task,
                                 const std::vector<plugin::SkillExecutorInstance*>& executors, EmergencyStop& stop)
    : task_(task), stop_(stop) {
  std::map<std::string, nlohmann::json> served;
  for (auto* executor : executors) {
    executors_[executor->name()] = executor;
    served[executor->name()] = executor->served();
  }
  std::vector<std::string> problems;
  for (const task::Skill& skill : task.skills) {
    auto it = served.find(skill.executor);
    if (it == served.end()) {
      problems.push_back("skill '" + skill.id + "': executor '" + skill.executor +
                         "' is not an enabled skill executor of workflow_config");
    } else if (!serves(it->second, skill.executor, executors_.at(skill.executor)->plugin().name, skill.id)) {
      problems.push_back("skill '" + skill.id + "': executor '" + skill.executor +
                         "' does not serve it (it serves " + it->second.dump() + ")");
    }
  }
  if (!problems.empty()) {
    std::string message = "skill dispatch cannot start:";
    for (const auto& p : problems) message += "\n  " + p;
    throw std::runtime_error(message);
  }
}

const SkillRun& SkillDispatcher::start(const std::string& skill_id, const nlohmann::json& parameters, double t) {
  last_refusal_.clear();
  try {
    return start_run(skill_id, parameters, t);
  } catch (const std::exception& e) {
    last_refusal_ = e.what();
    throw;
  }
}

const SkillRun& SkillDispatcher::start_run(const std::string& skill_id, const nlohmann::json& parameters, double t) {
  if (current_) {
    throw std::runtime_error("cannot start '" + skill_id + "': the robot is running '" +
                             current_->skill + "'");
  }
  const task::Skill* skill = task_.find_skill(skill_id);
  if (!skill) throw std::runtime_error("cannot start '" + skill_id + "': no such skill");
  auto executor = executors_.find(skill->executor);
  if (executor == executors_.end())
    throw std::runtime_error("cannot start '" + skill_id + "': executor '" + skill->executor + "' is not loaded");

  nlohmann::json merged = nlohmann::json::object();
  for (const auto& [key, value] : skill->parameters) merged[key] = to_json(value);
  if (parameters.is_object())
    for (const auto& [key, value] : parameters.items()) merged[key] = value;

  nlohmann::json invocation = {
      {"skill", skill->id},
      {"parameters", merged},
      {"program", skill->program ? nlohmann::json((task_.dir / *skill->program).string()) : nlohmann::json()},
      {"skill_definition", skill->definition},
  };
  SkillRun run;
  run.skill = skill->id;
  run.executor = skill->executor;
  run.parameters = merged;
  run.start_t = t;
  try {
    run.run = executor->second->start(invocation.dump());
  } catch (const std::exception& e) {
    throw std::runtime_error("cannot start '" + skill_id + "': " + e.what());
  }
  current_ = std::move(run);
  stop_.arm(executor->second, current_->run, current_->skill);
  return *current_;
}

const SkillRun& SkillDispatcher::start_program(plugin::SkillExecutorInstance& executor, const std::string& label,
                                               const std::vector<std::string>& lines, double t) {
  return start_operator(executor, label,
                        {{"skill", label},
                         {"parameters", nlohmann::json::object()},
                         {"program", nullptr},
                         {"skill_definition",
                          {{"id", label}, {"description", "an operator's robot command"}, {"x-inline-program", lines}}}},
                        t);
}

const SkillRun& SkillDispatcher::start_teleop(plugin::SkillExecutorInstance& executor, double t) {
  return start_operator(executor, kTeleopRunLabel,
                        {{"skill", kTeleopRunLabel}, {"parameters", nlohmann::json::object()}, {"teleop", true}}, t);
}

const SkillRun& SkillDispatcher::start_operator(plugin::SkillExecutorInstance& executor, const std::string& label,
                                                const nlohmann::json& invocation, double t) {
  if (current_) throw std::runtime_error("cannot start " + label + ": the robot is running '" + current_->skill + "'");
  SkillRun run;
  run.skill = label;
  run.executor = executor.name();
  run.start_t = t;
  run.operator_motion = true;
  run.run = executor.start(invocation.dump());
  current_ = std::move(run);
  stop_.arm(&executor, current_->run, current_->skill);
  return *current_;
}

std::optional<SkillRun> SkillDispatcher::poll(double t) {
  if (!current_) return std::nullopt;
  plugin::RunStatus status;
  try {
    status = executors_.at(current_->executor)->status(current_->run);
  } catch (const std::exception& e) {
    status.state = AURA_RUN_FAILED;
    status.message = std::string("status failed: ") + e.what();
  }
  current_->progress = status.progress;
  if (status.state == AURA_RUN_RUNNING) return std::nullopt;
  stop_.disarm();
  SkillRun done = std::move(*current_);
  current_.reset();
  done.state = status.state;
  done.message = status.message;
  done.end_t = t;
  finished_.push_back(done);
  return done;
}

std::optional<SkillRun> SkillDispatcher::cancel(double t, const std::string& reason) {
  if (!current_) return std::nullopt;
  stop_.disarm();
  try {
    executors_.at(current_->executor)->cancel(current_->run);
  } catch (const std::exception& e) {
    spdlog::error("cancelling '{}' failed: {}", current_->skill, e.what());
  }
  SkillRun done = std::move(*current_);
  current_.reset();
  done.state = AURA_RUN_CANCELLED;
  done.message = reason;
  done.end_t = t;
  finished_.push_back(done);
  return done;
}

}  // namespace aura::runtime
