#include "skill_ledger.hpp"

#include <algorithm>
#include <iterator>

#include <spdlog/spdlog.h>

#include "aura/world/task_adapter.hpp"

namespace aura::runtime {

void apply_runtime_patch(world::WorldModel& world, RunOutputs& outputs, nlohmann::json patch, double t) {
  world::Evidence evidence;
  evidence.source = kRuntimeSource;
  evidence.t = t;
  evidence.patch = std::move(patch);
  const auto result = world.apply(evidence);
  for (const auto& r : result.rejections) spdlog::error("runtime write refused: {}", r.to_string());
  outputs.evidence({{"t", t}, {"source", kRuntimeSource}, {"sequence", 0}, {"patch", evidence.patch}});
}

nlohmann::json chosen_arguments(const task::Task& task, const SkillRun& run) {
  nlohmann::json out = nlohmann::json::object();
  const task::Skill* skill = task.find_skill(run.skill);
  if (!skill || !run.parameters.is_object()) return out;
  for (const auto& [key, value] : run.parameters.items()) {
    if (!skill->parameter_kinds.contains(key)) continue;
    const auto bound = skill->parameters.find(key);
    if (bound == skill->parameters.end() || task::to_json(bound->second) != value) out[key] = value;
  }
  return out;
}

// extensions.skills.<id>: the skill's last status, its runs and failures, and when the
// last run started and ended. A run with arguments (a template the engine bound) is also
// counted under "instances", one entry per argument set {parameters, status, runs,
// failures, last_start, last_end} (failures: runs that ended failed or cancelled), so an
// engine can stop retrying one failing move without blocking the template's other moves.
nlohmann::json SkillLedger::skill_patch(const std::string& skill, const nlohmann::json& parameters,
                                        const std::string& status, double t) {
  nlohmann::json& entry = skill_status_[skill];
  if (entry.is_null()) entry = {{"runs", 0}};
  const auto update = [&](nlohmann::json& e) {
    e["status"] = status;
    if (status == "running") {
      e["runs"] = e.value("runs", 0) + 1;
      e["last_start"] = t;
    } else {
      e["last_end"] = t;
      if (status == "failed" || status == "cancelled") e["failures"] = e.value("failures", 0) + 1;
    }
  };
  update(entry);
  if (parameters.is_object() && !parameters.empty()) {
    nlohmann::json& instances = entry["instances"];
    if (!instances.is_array()) instances = nlohmann::json::array();
    auto it = std::find_if(instances.begin(), instances.end(),
                           [&](const nlohmann::json& i) { return i["parameters"] == parameters; });
    if (it == instances.end()) {
      instances.push_back({{"parameters", parameters}, {"runs", 0}, {"failures", 0}});
      it = std::prev(instances.end());
    }
    update(*it);
  }
  return {{"extensions", {{"skills", {{skill, entry}}}}}};
}

void SkillLedger::started(const std::string& skill, const nlohmann::json& parameters, double t,
                          const std::string& started_by) {
  skill_status_[skill]["started_by"] = started_by;
  nlohmann::json patch = skill_patch(skill, parameters, "running", t);
  patch["robot"] = {{"status", "busy"}};
  patch["events"] = nlohmann::json::array({{{"type", "skill_started"}, {"skill", skill}}});
  apply_runtime_patch(world_, outputs_, std::move(patch), t);
}

void SkillLedger::motion_started(const SkillRun& run, double t) {
  apply_runtime_patch(world_, outputs_,
                      {{"robot", {{"status", "busy"}}},
                       {"events", nlohmann::json::array({{{"type", "robot_motion_started"}, {"command", run.skill}}})}},
                      t);
}

void SkillLedger::finished(const SkillRun& run, double t) {
  const std::string status = run_state_name(run.state);
  if (run.operator_motion) {
    spdlog::info("{} {} after {:.1f} s{}{}", run.skill, status, run.end_t - run.start_t, run.message.empty() ? "" : ": ",
                 run.message);
    apply_runtime_patch(world_, outputs_,
                        {{"robot", {{"status", "idle"}}},
                         {"events", nlohmann::json::array({{{"type", "robot_motion_" + status},
                                                            {"command", run.skill},
                                                            {"message", run.message}}})}},
                        t);
    return;
  }
  spdlog::info("skill '{}' {} after {:.1f} s{}{}", run.skill, status, run.end_t - run.start_t,
               run.message.empty() ? "" : ": ", run.message);
  if (run.state == AURA_RUN_SUCCEEDED) {
    if (const task::Skill* skill = task_.find_skill(run.skill)) {
      world::Evidence effects = world::skill_effects_evidence(world_, *skill, t);
      const auto result = world_.apply(effects);
      for (const auto& r : result.rejections) spdlog::error("effects of '{}' refused: {}", run.skill, r.to_string());
      outputs_.evidence({{"t", t}, {"source", effects.source}, {"sequence", 0}, {"patch", effects.patch}});
    }
  }
  nlohmann::json patch = skill_patch(run.skill, run.parameters, status, t);
  patch["robot"] = {{"status", "idle"}};
  patch["events"] =
      nlohmann::json::array({{{"type", "skill_" + status}, {"skill", run.skill}, {"message", run.message}}});
  apply_runtime_patch(world_, outputs_, std::move(patch), t);
}

void SkillLedger::interrupted(const SkillRun& run, double t, const std::string& by) {
  finished(run, t);
  nlohmann::json patch = {{"extensions", {{"skills", {{run.skill, recovered_entry(run)}}}}}};
  patch["events"] = nlohmann::json::array({{{"type", "skill_interrupted"}, {"skill", run.skill}, {"by", by}}});
  apply_runtime_patch(world_, outputs_, std::move(patch), t);
}

void SkillLedger::rejected(const std::string& skill, const std::string& why, double t) {
  apply_runtime_patch(
      world_, outputs_,
      {{"events", nlohmann::json::array({{{"type", "skill_rejected"}, {"skill", skill}, {"message", why}}})}}, t);
}

nlohmann::json SkillLedger::recovered_entry(const SkillRun& run) {
  nlohmann::json& entry = skill_status_[run.skill];
  entry["recovered"] = entry.value("recovered", 0) + 1;
  if (!entry.contains("instances") || !entry["instances"].is_array()) return entry;
  for (auto& instance : entry["instances"]) {
    bool same = instance["parameters"].is_object();
    for (const auto& [key, value] : instance["parameters"].items())
      same = same && run.parameters.contains(key) && run.parameters[key] == value;
    if (!same) continue;
    instance["recovered"] = instance.value("recovered", 0) + 1;
    break;
  }
  return entry;
}

}  // namespace aura::runtime
