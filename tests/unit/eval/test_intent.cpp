// Intent metrics: ground truth derived from annotations, and each metric worked by hand.
#include <catch2/catch.hpp>

#include "aura/eval/intent.hpp"

using namespace aura::eval;
using nlohmann::json;

namespace {
Annotations tea() {
  Annotations a;
  a.duration = 30.0;
  a.steps = {{"s1", 0.0, 10.0}, {"s2", 10.0, 20.0}, {"s3", 22.0, 28.0}};
  a.state_keyframes = {{0.0, json{{"water", false}, {"cups", 0}}}, {12.0, json{{"water", true}}}};
  return a;
}
}  // namespace

TEST_CASE("Intent ground truth at time t") {
  const auto at5 = intent_ground_truth(tea(), 5.0);
  CHECK(at5.steps == std::map<std::string, std::string>{{"s1", "in_progress"}, {"s2", "pending"}, {"s3", "pending"}});
  CHECK(at5.current_action == "s1");
  CHECK(at5.next_action == "s2");
  CHECK(at5.state == json{{"water", false}, {"cups", 0}});
  const auto at10 = intent_ground_truth(tea(), 10.0);  // end is exclusive, start inclusive
  CHECK(at10.steps.at("s1") == "completed");
  CHECK(at10.current_action == "s2");
  const auto at21 = intent_ground_truth(tea(), 21.0);
  CHECK(at21.current_action == kIdleAction);
  CHECK(at21.next_action == "s3");
  CHECK(at21.state == json{{"water", true}, {"cups", 0}});  // keyframes merge key-wise
  const auto at29 = intent_ground_truth(tea(), 29.0);
  CHECK(at29.next_action == kNoNextAction);
}

TEST_CASE("Intent metrics by hand") {
  const std::string log =
      R"({"t": 5, "steps": {"s1": "in_progress", "s2": "pending", "s3": "pending"}, "current_action": "s1", "next_action": "s2", "state": {"water": false, "cups": 0}})" "\n"
      R"({"t": 21, "steps": {"s1": "completed", "s2": "in_progress"}, "current_action": "s2", "next_action": "s3", "state": {"water": false, "cups": 0.0}})" "\n"
      R"({"t": 29, "steps": {"s1": "completed", "s2": "completed", "s3": "completed"}, "current_action": "idle", "next_action": "s3", "state": {"water": true, "cups": 1}})" "\n";
  const auto records = parse_intent_log(log, "intent.jsonl");
  REQUIRE(records.size() == 3);
  const IntentMetrics m = score_intent(tea(), records);
  CHECK(m.records == 3);
  // 9 (record, step) pairs: t=21 has s2 wrong and s3 missing.
  CHECK(m.step_status_accuracy == Approx(7.0 / 9.0));
  // per step: s1 right 3/3, s2 wrong at t=21, s3 missing at t=21.
  CHECK(m.per_step_accuracy == std::map<std::string, double>{{"s1", 1.0}, {"s2", 2.0 / 3.0}, {"s3", 2.0 / 3.0}});
  // completed 8/9, in_progress 2/3, pending 4/5.
  CHECK(m.step_status_macro_f1 == Approx((8.0 / 9.0 + 2.0 / 3.0 + 4.0 / 5.0) / 3.0));
  // current: truth [s1, idle, idle], pred [s1, s2, idle] -> s1 1, idle 2/3, s2 0.
  CHECK(m.current_action_accuracy == Approx(2.0 / 3.0));
  CHECK(m.current_action_macro_f1 == Approx(5.0 / 9.0));
  // next: truth [s2, s3, none], pred [s2, s3, s3] -> s2 1, s3 2/3, none 0.
  CHECK(m.next_action_accuracy == Approx(2.0 / 3.0));
  CHECK(m.next_action_macro_f1 == Approx(5.0 / 9.0));
  // state pairs: 2 + 2 + 2, right 2 + 1 (cups 0.0 == 0) + 1.
  CHECK(m.state_pairs == 6);
  CHECK(m.state_accuracy == Approx(4.0 / 6.0));
  CHECK(m.combined_f1 == Approx((m.step_status_macro_f1 + 5.0 / 9.0 + 5.0 / 9.0) / 3.0));
}

TEST_CASE("Intent: macro-F1 basics") {
  CHECK(macro_f1({"a", "a", "b"}, {"a", "a", "b"}) == 1.0);
  CHECK(macro_f1({"a", "b"}, {"b", "a"}) == 0.0);
  CHECK(macro_f1({"a", "a"}, {"a", ""}) == Approx(2.0 / 3.0));  // a missing answer is a miss, not a class
  CHECK_THROWS(macro_f1({"a"}, {}));
  CHECK_THROWS_WITH(score_intent(tea(), {}), Catch::Contains("no intent records"));
}

TEST_CASE("Intent log: malformed records are refused with line and field") {
  const auto errors_of = [](const std::string& text) {
    std::vector<std::string> out;
    try {
      parse_intent_log(text, "intent.jsonl");
    } catch (const aura::DiagnosticError& error) {
      for (const auto& d : error.diagnostics()) out.push_back(d.to_string());
    }
    return out;
  };
  CHECK(errors_of(R"({"t": 1, "steps": {"s1": "done"}, "current_action": "s1", "next_action": "s2", "state": {}})") ==
        std::vector<std::string>{
            "intent.jsonl:1: /steps/s1: found string \"done\", expected \"completed\", \"in_progress\" or \"pending\""});
  CHECK(errors_of("\n" R"({"t": 1, "steps": {}, "next_action": "s2", "state": {}})") ==
        std::vector<std::string>{"intent.jsonl:2: /current_action: missing, expected a string"});
  CHECK(errors_of(R"({"t": -1, "steps": {}, "current_action": "a", "next_action": "b", "state": []})") ==
        std::vector<std::string>{"intent.jsonl:1: /t: found -1.0, expected a time >= 0",
                                 "intent.jsonl:1: /state: found array, expected an object"});
}
