// aura/decision/decision.hpp -- the decision the core acts on (paper §3.5.2).
//
// A decision engine answers each tick with one JSON object (aura/plugin.h, "decide"):
//   {"type": "WAIT|EXECUTE_ACTION|ASK_HUMAN|SPEAK|COMPLETE_TASK|ABORT",
//    "action": skill id|null, "target": any, "parameters": {...}|null, "confidence": 0..1,
//    "message": text, "reason": text, "trace": [...], ...anything else the engine keeps}.
// parse_decision() reads it once into a Decision: the fields the host acts on are typed and
// checked (EXECUTE_ACTION needs an "action" string), every other field is kept verbatim in
// `extra` (an engine keeps state there, e.g. its timers). to_row() gives the decision-log
// row (decisions.jsonl): "type" named "decision", "action" and "target" null when absent,
// "confidence" 1.0 and "trace" [] by default, absent optional fields left out.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

namespace aura::decision {

enum class DecisionType { wait, execute_action, ask_human, speak, complete_task, abort };

// Every type, in the order of the enum (and of the names in messages).
inline constexpr std::array<DecisionType, 6> kDecisionTypes = {
    DecisionType::wait,  DecisionType::execute_action, DecisionType::ask_human,
    DecisionType::speak, DecisionType::complete_task,  DecisionType::abort};

const char* to_string(DecisionType type);  // "WAIT", "EXECUTE_ACTION", ...
std::optional<DecisionType> decision_type_from_string(std::string_view text);
// "WAIT, EXECUTE_ACTION, ASK_HUMAN, SPEAK, COMPLETE_TASK<last_separator>ABORT", for messages.
std::string decision_type_names(std::string_view last_separator = ", ");

struct Decision {
  DecisionType type = DecisionType::wait;
  std::optional<std::string> action;         // the skill to run; nullopt: null
  nlohmann::json target;                     // what the engine aims at, as it sent it; null: none
  std::optional<nlohmann::json> parameters;  // the skill's arguments: an object or null; nullopt: absent
  double confidence = 1.0;                   // in [0, 1]
  std::optional<std::string> message;        // text to say or ask (SPEAK, ASK_HUMAN)
  std::optional<std::string> reason;         // why (ABORT: the cancel reason)
  nlohmann::json trace = nlohmann::json::array();  // the engine's account, one entry per step
  nlohmann::json extra = nlohmann::json::object();  // every other field, verbatim

  const std::string& skill() const;  // the action, "" when null
  // What SPEAK / ASK_HUMAN say: the message, else the reason, else "".
  const std::string& text() const;
};

// Thrown by parse_decision: what() names the field and what was expected, e.g.
// "/confidence: found a string, expected a number in [0, 1]".
class DecisionError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// Reads an engine's answer (already parsed JSON). Fields "t" and "cycle" are the log's
// and are dropped. Throws DecisionError.
Decision parse_decision(nlohmann::json answer);

// The decision-log row of `decision` at time t in cycle `cycle`.
nlohmann::json to_row(const Decision& decision, double t, std::uint64_t cycle);

}  // namespace aura::decision
