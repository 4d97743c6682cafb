// auraplug/affordance/affordance.hpp -- which skills the robot could start now, and for every
// other skill why not (paper §3.3.6).
//
// A skill is feasible when none of these holds, each giving one reason (all are listed):
//   "already ran (<status>, N runs)"  running, succeeded, or N >= max_attempts runs
//   "step <id> <status>"              a trigger_after_steps step not completed
//   "robot <status>"                  robot.status is not idle
//   "precondition false: <expression> (read f == v, ...)" / "precondition undetermined: ..."
//   "<object> held by <human>" / "<object> location unknown" / "<object> at <region> is out
//   of reach"                         for every scene object the skill touches (named in its
//                                     parameters or its effects)
// The reachable regions are `reachable_regions` (default: every region); an object the
// robot holds is reachable.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "aura/task/task.hpp"

namespace aura::affordance {

struct Config {
  std::vector<std::string> reachable_regions;  // empty = every region of the scene
  int max_attempts = 1;
};

inline constexpr const char* kConfigSchema = R"({
  "type": "object",
  "additionalProperties": false,
  "properties": {
    "reachable_regions": {"type": "array", "items": {"type": "string"}, "uniqueItems": true},
    "max_attempts": {"type": "integer", "minimum": 1}
  }
})";

// Throws std::invalid_argument naming a reachable region the scene does not have.
Config parse_config(const nlohmann::json& config, const task::Task& task);

struct SkillAffordance {
  std::string skill;
  std::vector<std::string> reasons;  // empty = feasible
  bool feasible() const { return reasons.empty(); }
};

// Every skill of the task, in file order, against the snapshot (docs/world-model.md).
std::vector<SkillAffordance> assess(const task::Task& task, const Config& config, const nlohmann::json& snapshot);

// {"extensions": {"affordance": {"feasible": [ids], "infeasible": {id: [reasons] | null}}}}
// (null for a feasible skill, so merging the patch removes a reason list that no longer applies)
nlohmann::json to_evidence(const std::vector<SkillAffordance>& affordances);

}  // namespace aura::affordance
