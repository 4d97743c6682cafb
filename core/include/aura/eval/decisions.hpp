// aura/eval/decisions.hpp -- decision-tick logs to prediction tracks (paper §3.1.3).
//
// A decision log is JSON Lines, one object per tick: {"t", "decision", "action", "target",
// "confidence", "trace"}; t is seconds from episode start and never decreases. A tick
// whose decision is one of the counted types (default: EXECUTE_ACTION) and whose action is
// a non-empty string is an intervention tick. A tick's optional "parameters" object (the
// template skill's arguments) goes with its action: consecutive intervention ticks with the
// same action and parameters merge into one interval [t_first, t_after_last), where t_after_last is the time
// of the next tick of any kind, or the duration after the last tick. Every other tick
// (WAIT, ASK_HUMAN, SPEAK, COMPLETE_TASK, ABORT, or a counted type with a null action)
// counts as WAIT: it closes the open interval and adds nothing. The types are the core's
// (aura/decision/decision.hpp).
#pragma once

#include <set>
#include <string>
#include <vector>

#include "aura/eval/track.hpp"

namespace aura::eval {

struct DecisionTick {
  double t = 0.0;
  std::string decision;  // a DecisionType's name (to_string)
  std::string action;  // empty when null
  nlohmann::json parameters = nullptr;  // null when absent, null or {}
};

// Parse JSONL text; errors name file:line and the field pointer. Throws DiagnosticError.
std::vector<DecisionTick> parse_decision_log(const std::string& text, const std::string& file);

// Throws std::invalid_argument for an unknown counted type or a tick past the duration.
Track merge_ticks(const std::vector<DecisionTick>& ticks, double duration,
                  const std::set<std::string>& counted_types = {"EXECUTE_ACTION"});

}  // namespace aura::eval
