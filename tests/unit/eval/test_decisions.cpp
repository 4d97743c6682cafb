// Decision ticks -> prediction intervals [t_first, t_after_last).
#include <catch2/catch.hpp>

#include <stdexcept>

#include "aura/eval/decisions.hpp"

using namespace aura::eval;

namespace {
std::vector<std::string> errors_of(const std::string& text) {
  try {
    parse_decision_log(text, "decisions.jsonl");
  } catch (const aura::DiagnosticError& error) {
    std::vector<std::string> out;
    for (const auto& d : error.diagnostics()) out.push_back(d.to_string());
    return out;
  }
  return {};
}
}  // namespace

TEST_CASE("Decisions: consecutive same-action ticks merge; other decisions count as WAIT") {
  const std::string log =
      R"({"t": 0.0, "decision": "WAIT", "action": null, "target": null, "confidence": 0.9, "trace": []})" "\n"
      R"({"t": 1.0, "decision": "EXECUTE_ACTION", "action": "fetch", "target": "bottle", "confidence": 0.8, "trace": {}})" "\n"
      R"({"t": 2.0, "decision": "EXECUTE_ACTION", "action": "fetch"})" "\n"
      R"({"t": 3.0, "decision": "EXECUTE_ACTION", "action": "hold"})" "\n"
      "\n"
      R"({"t": 4.0, "decision": "SPEAK", "action": "hold"})" "\n"
      R"({"t": 5.0, "decision": "EXECUTE_ACTION", "action": "hold"})" "\n"
      R"({"t": 6.0, "decision": "EXECUTE_ACTION", "action": null})" "\n"
      R"({"t": 7.0, "decision": "EXECUTE_ACTION", "action": "fetch"})" "\n";
  const auto ticks = parse_decision_log(log, "decisions.jsonl");
  REQUIRE(ticks.size() == 8);
  const Track track = merge_ticks(ticks, 10.0);
  CHECK(track.duration == 10.0);
  CHECK(track.events == std::vector<Event>{{"fetch", 1.0, 3.0}, {"hold", 3.0, 4.0}, {"hold", 5.0, 6.0}, {"fetch", 7.0, 10.0}});

  SECTION("counting SPEAK ticks too joins the hold run across t = 4") {
    const Track with_speak = merge_ticks(ticks, 10.0, {"EXECUTE_ACTION", "SPEAK"});
    CHECK(with_speak.events == std::vector<Event>{{"fetch", 1.0, 3.0}, {"hold", 3.0, 6.0}, {"fetch", 7.0, 10.0}});
  }
  SECTION("unknown decision types and ticks past the duration are refused") {
    CHECK_THROWS_WITH(merge_ticks(ticks, 10.0, {"EXECUTE"}), Catch::Contains("unknown decision type \"EXECUTE\""));
    CHECK_THROWS_WITH(merge_ticks(ticks, 6.5), Catch::Contains("tick 8 at t = 7.0 s is past the duration 6.5 s"));
  }
}

TEST_CASE("Decisions: ticks at the same time give no zero-length interval") {
  const std::vector<DecisionTick> ticks = {{1.0, "EXECUTE_ACTION", "a"}, {1.0, "WAIT", ""}};
  CHECK(merge_ticks(ticks, 5.0).events.empty());
}

TEST_CASE("Decisions: malformed lines are reported with line number and field") {
  CHECK(errors_of("{\"t\": 1, \"decision\": \"WAIT\"}\n{\"t\": \"x\", \"decision\": \"WAIT\"}\n") ==
        std::vector<std::string>{"decisions.jsonl:2: /t: found string \"x\", expected a number"});
  CHECK(errors_of("{\"t\": 2, \"decision\": \"WAIT\"}\n{\"t\": 1, \"decision\": \"WAIT\"}\n") ==
        std::vector<std::string>{
            "decisions.jsonl:2: /t: t 1.0 is before the previous tick's 2.0, expected ticks in time order"});
  CHECK(errors_of("{\"t\": 1, \"decision\": \"JUMP\"}\n") ==
        std::vector<std::string>{"decisions.jsonl:1: /decision: found string \"JUMP\", expected one of WAIT, "
                                 "EXECUTE_ACTION, ASK_HUMAN, SPEAK, COMPLETE_TASK, ABORT"});
  CHECK(errors_of("{\"t\": 1, \"decision\": \"WAIT\", \"action\": 3}\n") ==
        std::vector<std::string>{"decisions.jsonl:1: /action: found number 3, expected a string or null"});
  CHECK(errors_of("[1, 2]\n") ==
        std::vector<std::string>{"decisions.jsonl:1: found array, expected one JSON object per line"});
  const auto broken = errors_of("{\"t\": 1, \"decision\": \"WAIT\"}\n{\"t\": \n");
  REQUIRE(broken.size() == 1);
  CHECK(broken[0].rfind("decisions.jsonl:2:", 0) == 0);
  CHECK(broken[0].find("invalid JSON") != std::string::npos);
  CHECK(errors_of("{\"decision\": \"WAIT\"}").at(0) == "decisions.jsonl:1: /t: missing, expected a number");
}
