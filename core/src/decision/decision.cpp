#include "aura/decision/decision.hpp"

#include <utility>

namespace aura::decision {

namespace {

constexpr std::array<const char*, kDecisionTypes.size()> kNames = {
    "WAIT", "EXECUTE_ACTION", "ASK_HUMAN", "SPEAK", "COMPLETE_TASK", "ABORT"};

const std::string kEmpty;

// "null", "a string", "an object", ...
std::string kind(const nlohmann::json& value) {
  if (value.is_null()) return "null";
  const std::string name = value.type_name();
  return (name[0] == 'a' || name[0] == 'o' ? "an " : "a ") + name;
}

[[noreturn]] void refuse(std::string_view field, const nlohmann::json& found, std::string_view expected) {
  throw DecisionError("/" + std::string(field) + ": found " + kind(found) + ", expected " + std::string(expected));
}

std::optional<std::string> optional_string(nlohmann::json& value, std::string_view field, bool null_allowed) {
  if (value.is_string()) return std::move(value.get_ref<std::string&>());
  if (null_allowed && value.is_null()) return std::nullopt;
  refuse(field, value, null_allowed ? "a string or null" : "a string");
}

// Moves one field of the answer into its typed place; false when it is not a typed field.
bool read_typed(Decision& d, const std::string& key, nlohmann::json& value) {
  if (key == "action") {
    d.action = optional_string(value, key, true);
  } else if (key == "target") {
    d.target = std::move(value);
  } else if (key == "parameters") {
    if (!value.is_object() && !value.is_null()) refuse(key, value, "an object or null");
    d.parameters = std::move(value);
  } else if (key == "confidence") {
    if (!value.is_number()) refuse(key, value, "a number in [0, 1]");
    const double c = value.get<double>();
    if (!(c >= 0.0 && c <= 1.0)) throw DecisionError("/confidence: found " + value.dump() + ", expected a number in [0, 1]");
    d.confidence = c;
  } else if (key == "message") {
    d.message = optional_string(value, key, false);
  } else if (key == "reason") {
    d.reason = optional_string(value, key, false);
  } else if (key == "trace") {
    if (!value.is_array()) refuse(key, value, "an array");
    d.trace = std::move(value);
  } else {
    return false;
  }
  return true;
}

}  // namespace

const char* to_string(DecisionType type) { return kNames[static_cast<std::size_t>(type)]; }

std::optional<DecisionType> decision_type_from_string(std::string_view text) {
  for (const DecisionType type : kDecisionTypes)
    if (text == to_string(type)) return type;
  return std::nullopt;
}

std::string decision_type_names(std::string_view last_separator) {
  std::string out;
  for (std::size_t i = 0; i < kNames.size(); ++i) {
    if (i > 0) out += i + 1 == kNames.size() ? last_separator : std::string_view(", ");
    out += kNames[i];
  }
  return out;
}

const std::string& Decision::skill() const { return action ? *action : kEmpty; }

const std::string& Decision::text() const { return message ? *message : reason ? *reason : kEmpty; }

Decision parse_decision(nlohmann::json answer) {
  if (!answer.is_object()) throw DecisionError("found " + kind(answer) + ", expected a JSON object");
  const auto type = answer.find("type");
  if (type == answer.end()) throw DecisionError("/type: missing, expected one of " + decision_type_names());
  const auto parsed = type->is_string() ? decision_type_from_string(type->get_ref<const std::string&>()) : std::nullopt;
  if (!parsed)
    throw DecisionError("/type: found " + type->dump() + ", expected one of " + decision_type_names());
  Decision d;
  d.type = *parsed;
  for (auto& [key, value] : answer.items()) {
    // "type" is read above; "t", "cycle" and "decision" are the log row's own.
    if (key == "type" || key == "t" || key == "cycle" || key == "decision") continue;
    if (!read_typed(d, key, value)) d.extra[key] = std::move(value);
  }
  if (d.type == DecisionType::execute_action && !d.action)
    throw DecisionError("/action: found null or nothing with EXECUTE_ACTION, expected the skill id to run");
  return d;
}

nlohmann::json to_row(const Decision& d, double t, std::uint64_t cycle) {
  nlohmann::json row = d.extra;
  row["t"] = t;
  row["cycle"] = cycle;
  row["decision"] = to_string(d.type);
  row["action"] = d.action ? nlohmann::json(*d.action) : nlohmann::json();
  row["target"] = d.target;
  row["confidence"] = d.confidence;
  row["trace"] = d.trace;
  if (d.parameters) row["parameters"] = *d.parameters;
  if (d.message) row["message"] = *d.message;
  if (d.reason) row["reason"] = *d.reason;
  return row;
}

}  // namespace aura::decision
