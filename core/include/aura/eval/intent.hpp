// aura/eval/intent.hpp -- scoring the intent monitor's per-call outputs (paper §5.2).
//
// Prediction record (one JSON object per line of intent.jsonl):
//   {"t": seconds, "steps": {"<step>": "completed|in_progress|pending", ...},
//    "current_action": "<step>|idle", "next_action": "<step>|none", "state": {...}}
// Ground truth at time t, from annotations.json:
//   step status: completed if t >= end, in_progress if start <= t < end, else pending;
//   current action: the in-progress step that started last (earlier in the file on ties),
//                   or "idle";
//   next action: the step with the smallest start > t (earlier in the file on ties), or
//                "none";
//   state: the key-wise merge, in time order, of every keyframe with keyframe.t <= t.
// Metrics: step-status accuracy (overall and per step) and macro-F1 over (record, annotated
// step) pairs (a step missing from the record is wrong); current-action accuracy and macro-F1; next-action
// accuracy and macro-F1; state accuracy over (record, GT variable) pairs; Combined F1 = the
// mean of the three macro-F1s. Macro-F1 averages per-class F1 over every label seen in
// the GT or the predictions.
#pragma once

#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "aura/eval/track.hpp"

namespace aura::eval {

inline const std::string kIdleAction = "idle";
inline const std::string kNoNextAction = "none";

struct IntentRecord {
  double t = 0.0;
  std::map<std::string, std::string> steps;  // step -> status
  std::string current_action;
  std::string next_action;
  nlohmann::json state = nlohmann::json::object();
};

struct IntentGroundTruth {
  std::map<std::string, std::string> steps;
  std::string current_action;
  std::string next_action;
  nlohmann::json state = nlohmann::json::object();
};

// Throws DiagnosticError naming file:line and the field.
std::vector<IntentRecord> parse_intent_log(const std::string& text, const std::string& file);

IntentGroundTruth intent_ground_truth(const Annotations& annotations, double t);

struct IntentMetrics {
  std::size_t records = 0;
  double step_status_accuracy = 0.0;
  std::map<std::string, double> per_step_accuracy;  // step id -> accuracy over the records
  double step_status_macro_f1 = 0.0;
  double current_action_accuracy = 0.0;
  double current_action_macro_f1 = 0.0;
  double next_action_accuracy = 0.0;
  double next_action_macro_f1 = 0.0;
  double state_accuracy = 0.0;  // 0 when no record has GT state
  std::size_t state_pairs = 0;
  double combined_f1 = 0.0;
};

// Throws std::invalid_argument when there are no records.
IntentMetrics score_intent(const Annotations& annotations, const std::vector<IntentRecord>& records);

// Macro-F1 over the union of labels of `truth` and `predicted` (same length).
double macro_f1(const std::vector<std::string>& truth, const std::vector<std::string>& predicted);

}  // namespace aura::eval
