// The typed decision: engine answer -> Decision (checked once) -> decision-log row.
#include <catch2/catch.hpp>

#include "aura/decision/decision.hpp"

using namespace aura::decision;
using nlohmann::json;

namespace {
std::string refusal(const json& answer) {
  try {
    parse_decision(answer);
  } catch (const DecisionError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST_CASE("Decision: every type has one name, both ways") {
  for (const DecisionType type : kDecisionTypes) CHECK(decision_type_from_string(to_string(type)) == type);
  CHECK(std::string(to_string(DecisionType::execute_action)) == "EXECUTE_ACTION");
  CHECK_FALSE(decision_type_from_string("EXECUTE").has_value());
  CHECK_FALSE(decision_type_from_string("wait").has_value());
  CHECK(decision_type_names(" or ") == "WAIT, EXECUTE_ACTION, ASK_HUMAN, SPEAK, COMPLETE_TASK or ABORT");
}

TEST_CASE("Decision: an engine answer is typed, and its other fields are kept verbatim in the row") {
  const json answer = json::parse(R"({"type": "EXECUTE_ACTION", "action": "fetch", "target": {"item": "cup"},
      "parameters": {"item": "cup"}, "confidence": 0.9, "message": "", "source": "auto:fetch",
      "trace": ["auto:fetch ✓"], "timers": {"r1": 2.5}, "t": 99, "cycle": 7, "decision": "WAIT"})");
  const Decision d = parse_decision(answer);
  CHECK(d.type == DecisionType::execute_action);
  CHECK(d.skill() == "fetch");
  CHECK(d.parameters == json{{"item", "cup"}});
  CHECK(d.confidence == 0.9);
  CHECK(d.text().empty());
  CHECK(d.extra == json{{"source", "auto:fetch"}, {"timers", {{"r1", 2.5}}}});
  const json row = to_row(d, 1.5, 3);
  CHECK(row.dump() ==
        R"({"action":"fetch","confidence":0.9,"cycle":3,"decision":"EXECUTE_ACTION","message":"","parameters":{"item":"cup"},)"
        R"("source":"auto:fetch","t":1.5,"target":{"item":"cup"},"timers":{"r1":2.5},"trace":["auto:fetch ✓"]})");
}

TEST_CASE("Decision: absent fields take the log's defaults; optional ones stay out of the row") {
  const Decision d = parse_decision(json{{"type", "SPEAK"}, {"reason", "hello"}});
  CHECK(d.text() == "hello");
  CHECK(to_row(d, 0.0, 0).dump() ==
        R"({"action":null,"confidence":1.0,"cycle":0,"decision":"SPEAK","reason":"hello","t":0.0,"target":null,"trace":[]})");
  CHECK(parse_decision(json{{"type", "ASK_HUMAN"}, {"message", "which?"}, {"reason", "r"}}).text() == "which?");
}

TEST_CASE("Decision: a bad answer names the field and what was expected") {
  CHECK(refusal(json::array()) == "found an array, expected a JSON object");
  CHECK(refusal(json::object()) == "/type: missing, expected one of WAIT, EXECUTE_ACTION, ASK_HUMAN, SPEAK, COMPLETE_TASK, ABORT");
  CHECK(refusal(json{{"type", "GO"}}) ==
        "/type: found \"GO\", expected one of WAIT, EXECUTE_ACTION, ASK_HUMAN, SPEAK, COMPLETE_TASK, ABORT");
  CHECK(refusal(json{{"type", "EXECUTE_ACTION"}, {"action", nullptr}}) ==
        "/action: found null or nothing with EXECUTE_ACTION, expected the skill id to run");
  CHECK(refusal(json{{"type", "WAIT"}, {"action", 3}}) == "/action: found a number, expected a string or null");
  CHECK(refusal(json{{"type", "WAIT"}, {"confidence", "high"}}) == "/confidence: found a string, expected a number in [0, 1]");
  CHECK(refusal(json{{"type", "WAIT"}, {"confidence", 1.5}}) == "/confidence: found 1.5, expected a number in [0, 1]");
  CHECK(refusal(json{{"type", "EXECUTE_ACTION"}, {"action", "a"}, {"parameters", json::array()}}) ==
        "/parameters: found an array, expected an object or null");
  CHECK(refusal(json{{"type", "SPEAK"}, {"message", nullptr}}) == "/message: found null, expected a string");
  CHECK(refusal(json{{"type", "WAIT"}, {"trace", "one line"}}) == "/trace: found a string, expected an array");
}
