// skill_ledger.hpp (private to aura_runtime) -- what the world model knows of skill runs.
//
// The runtime's own writes (source "runtime") about the robot: a run started (status
// running, robot busy, skill_started), a run finished (the skill's effects on success, its
// status, robot idle, skill_<status>), a start refused (skill_rejected). Each write is
// applied at once and logged to evidence.jsonl. The ledger keeps extensions.skills.<id>:
// {status, runs, failures, recovered, last_start, last_end, started_by, instances:
// [{parameters, ...}]} (one instance per argument set of a template skill; started_by: the
// source of the decision that started the last run, "operator" for a manual trigger, which
// the engine reads to decide whether a reactive decision may interrupt it).
// THREAD: cycle thread only.
#pragma once

#include <map>
#include <string>

#include <nlohmann/json.hpp>

#include "aura/runtime/run_outputs.hpp"
#include "aura/runtime/skill_dispatcher.hpp"
#include "aura/task/task.hpp"
#include "aura/world/world_model.hpp"

namespace aura::runtime {

inline constexpr const char* kRuntimeSource = "runtime";

// Applies the runtime's own patch now and logs it to evidence.jsonl; refusals are logged.
void apply_runtime_patch(world::WorldModel& world, RunOutputs& outputs, nlohmann::json patch, double t);

// The arguments the caller chose for the run (a template's item, destination, ...): the
// part of an intervention's identity the evaluation matches on beyond the skill id.
// Arguments the skill binds itself are already in its id and stay out unless the caller
// overrode them. {} when nothing was chosen.
nlohmann::json chosen_arguments(const task::Task& task, const SkillRun& run);

class SkillLedger {
 public:
  SkillLedger(const task::Task& task, world::WorldModel& world, RunOutputs& outputs)
      : task_(task), world_(world), outputs_(outputs) {}

  void started(const std::string& skill, const nlohmann::json& parameters, double t, const std::string& started_by = "");
  // An operator motion (SkillRun::operator_motion) writes only robot.status and an event
  // robot_motion_started / robot_motion_<status> {"command": label, "message"}.
  void finished(const SkillRun& run, double t);
  void motion_started(const SkillRun& run, double t);
  // A run cancelled because a higher-priority decision interrupted it (`by`: that
  // decision's source): finished as cancelled, an "skill_interrupted" event, and forgiven
  // like a recovered run, so the interrupted skill may start again when its gates pass.
  void interrupted(const SkillRun& run, double t, const std::string& by);
  void rejected(const std::string& skill, const std::string& why, double t);
  // The skill's extensions.skills entry with one more "recovered" run (also under the
  // instance of the run's arguments): a run a safety stop ended no longer counts.
  nlohmann::json recovered_entry(const SkillRun& run);

 private:
  nlohmann::json skill_patch(const std::string& skill, const nlohmann::json& parameters, const std::string& status,
                             double t);

  const task::Task& task_;
  world::WorldModel& world_;
  RunOutputs& outputs_;
  std::map<std::string, nlohmann::json> skill_status_;  // skill -> its extensions.skills entry
};

}  // namespace aura::runtime
