// auraplug/intent/answer.hpp -- what the intent monitor asks the model to answer (a JSON Schema
// built from the task) and how an answer is checked before anything of it becomes evidence.
//
// The answer: {"steps": {<every DAG step>: "completed"|"in_progress"|"pending"},
//   "current_action": <step>|"idle", "next_action": <step>|"none",
//   "next_action_confidence": 0..1, "state": {<schema variables>}, "reasoning": "..."}.
//
// Validation keeps the previous belief for every part that is wrong and says why:
//  - not a JSON object, or no "steps" object: the whole answer is refused (`refused`);
//  - an unknown step, a status that is none of the three, a DAG step left out;
//  - an impossible transition: a step answered completed while one of its dependencies is
//    (after the other checks) pending -- repeated until no such step is left;
//  - current/next action naming no step, a confidence outside [0, 1];
//  - an unknown state variable or a value of the wrong type, enum value or bounds.
// Every other part is accepted; `evidence` holds exactly the accepted parts.
#pragma once

#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "auraplug/support/task_model.hpp"

namespace aura::intent {

inline const std::string kIdle = "idle";
inline const std::string kNone = "none";

// What the monitor believes (its previous output, or the ground truth injected in its place).
struct Belief {
  std::map<std::string, std::string> steps;  // every DAG step
  std::string current_action = kIdle;
  std::string next_action = kNone;
  double confidence = 0.0;
  nlohmann::json state = nlohmann::json::object();

  // The initial belief: every step pending, the schema's defaults.
  static Belief initial(const support::TaskModel& task);
  nlohmann::json to_json() const;  // {"steps", "current_action", "next_action", "confidence", "state"}
};

struct Validation {
  bool refused = false;               // nothing of the answer was usable
  std::vector<std::string> rejected;  // "<JSON pointer>: <reason>", in a fixed order
  Belief belief;                      // the previous belief with every accepted part applied
  nlohmann::json evidence = nlohmann::json::object();  // the accepted parts as a world patch ({} = none)
  std::string reasoning;
};

// The JSON Schema sent as response_format (strict: every property required).
nlohmann::json answer_schema(const support::TaskModel& task);

Validation validate_answer(const nlohmann::json& answer, const support::TaskModel& task, const Belief& previous);

}  // namespace aura::intent
