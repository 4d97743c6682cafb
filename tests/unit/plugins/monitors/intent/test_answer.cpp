// The intent answer's schema and validation, on the hand_layup task: every class of
// malformed answer is rejected with its pointer and reason, the previous belief is kept for
// it, and only the accepted parts become evidence.
#include <catch2/catch.hpp>

#include <algorithm>

#include "auraplug/intent/answer.hpp"
#include "aura/task/loader.hpp"

using aura::intent::Belief;
using aura::intent::validate_answer;
using nlohmann::json;

namespace {

const aura::support::TaskModel& task() {
  static const auto model = aura::support::TaskModel::from_read_task(
      aura::task::to_read_task_json(aura::task::load_task(std::string(AURA_SOURCE_DIR) + "/tasks/hand_layup")));
  return model;
}

// A valid answer: the first `done` steps completed, the next one in progress.
json answer(int done) {
  json steps = json::object();
  int i = 0;
  for (const auto& s : task().steps) {
    steps[s.id] = i < done ? "completed" : i == done ? "in_progress" : "pending";
    ++i;
  }
  return {{"steps", steps}, {"current_action", task().steps[static_cast<std::size_t>(done)].id},
          {"next_action", task().steps[static_cast<std::size_t>(done) + 1].id}, {"next_action_confidence", 0.7},
          {"state", {{"resin_added", true}, {"layers_placed", 0}}}, {"reasoning", "resin poured"}};
}

bool has(const std::vector<std::string>& v, const std::string& s) { return std::find(v.begin(), v.end(), s) != v.end(); }

}  // namespace

TEST_CASE("intent answer: a valid answer is accepted whole and becomes evidence") {
  const auto v = validate_answer(answer(3), task(), Belief::initial(task()));
  CHECK_FALSE(v.refused);
  CHECK(v.rejected.empty());
  CHECK(v.belief.steps.at("add_resin") == "completed");
  CHECK(v.belief.steps.at("add_hardener") == "in_progress");
  CHECK(v.belief.current_action == "add_hardener");
  CHECK(v.belief.confidence == 0.7);
  CHECK(v.reasoning == "resin poured");
  CHECK(v.evidence["steps"].size() == task().steps.size());
  CHECK(v.evidence["state"] == json::parse(R"({"resin_added": true, "layers_placed": 0,
      "predicted_next_action": "weigh_mixture", "predicted_next_action_confidence": 0.7})"));
  CHECK(v.evidence["confidence"] == 0.7);
}

TEST_CASE("intent answer: unknown steps, bad statuses and left-out steps are rejected one by one") {
  json a = answer(3);
  a["steps"]["add_resinn"] = "completed";
  a["steps"]["mix_resin"] = "done";
  a["steps"].erase("task_complete");
  const Belief previous = Belief::initial(task());
  const auto v = validate_answer(a, task(), previous);
  CHECK_FALSE(v.refused);
  CHECK(has(v.rejected, "/steps/add_resinn: unknown step (not in the task's DAG)"));
  CHECK(has(v.rejected, "/steps/mix_resin: found string \"done\", expected completed, in_progress or pending"));
  CHECK(has(v.rejected, "/steps/task_complete: missing; the previous status is kept"));
  CHECK(v.belief.steps.at("mix_resin") == "pending");  // previous
  CHECK_FALSE(v.evidence["steps"].contains("add_resinn"));
  CHECK_FALSE(v.evidence["steps"].contains("mix_resin"));
  CHECK(v.evidence["steps"]["add_resin"] == "completed");  // the valid part still goes
}

TEST_CASE("intent answer: a completed step whose dependency is pending is an impossible transition") {
  json a = answer(1);  // start completed, place_cup_on_scale in progress, the rest pending
  a["steps"]["add_hardener"] = "completed";  // depends on add_resin (pending)
  a["steps"]["weigh_mixture"] = "completed";  // depends on add_hardener: falls with it
  const auto v = validate_answer(a, task(), Belief::initial(task()));
  CHECK(has(v.rejected, "/steps/add_hardener: completed while its dependency add_resin is pending"));
  CHECK(has(v.rejected, "/steps/weigh_mixture: completed while its dependency add_hardener is pending"));
  CHECK(v.belief.steps.at("add_hardener") == "pending");
  CHECK(v.belief.steps.at("weigh_mixture") == "pending");
  CHECK_FALSE(v.evidence["steps"].contains("add_hardener"));
  CHECK(v.evidence["steps"]["start"] == "completed");

  // A dependency completed earlier (the previous belief) makes the same answer possible.
  Belief previous = Belief::initial(task());
  for (const char* s : {"start", "place_cup_on_scale", "add_resin"}) previous.steps[s] = "completed";
  json b = answer(1);
  b["steps"].erase("add_resin");  // left out: previous (completed) kept
  b["steps"]["add_hardener"] = "completed";
  const auto w = validate_answer(b, task(), previous);
  CHECK_FALSE(has(w.rejected, "/steps/add_hardener: completed while its dependency add_resin is pending"));
  CHECK(w.belief.steps.at("add_hardener") == "completed");
}

TEST_CASE("intent answer: wrong types in actions, confidence and state are rejected, the rest kept") {
  json a = answer(3);
  a["current_action"] = "dancing";
  a["next_action"] = 4;
  a["next_action_confidence"] = 1.5;
  a["state"] = {{"resin_added", "yes"}, {"layers_placed", 9}, {"glue", true}, {"current_phase", "lay_up"},
                {"mixture_mixed", false}};
  Belief previous = Belief::initial(task());
  previous.current_action = "add_resin";
  previous.confidence = 0.4;
  const auto v = validate_answer(a, task(), previous);
  CHECK(has(v.rejected, "/current_action: found string \"dancing\", expected a step of the DAG or \"idle\""));
  CHECK(has(v.rejected, "/next_action: found integer 4, expected a step of the DAG or \"none\""));
  CHECK(has(v.rejected, "/next_action_confidence: found number 1.5, expected a number in [0, 1]"));
  CHECK(has(v.rejected, "/state/resin_added: found string \"yes\", expected boolean"));
  CHECK(has(v.rejected, "/state/layers_placed: found integer 9, expected a value in [0.0, 4.0]"));
  CHECK(has(v.rejected, "/state/glue: unknown state variable \"glue\""));
  CHECK(v.belief.current_action == "add_resin");
  CHECK(v.belief.confidence == 0.4);
  CHECK(v.belief.state["resin_added"] == false);
  CHECK(v.evidence["state"] == json::parse(R"({"mixture_mixed": false})"));
  CHECK_FALSE(v.evidence.contains("confidence"));
}

TEST_CASE("intent answer: an answer that is not an object, or has no steps, is refused whole") {
  Belief previous = Belief::initial(task());
  previous.steps["start"] = "completed";
  for (const json& bad : {json("the operator is mixing"), json::array(), json{{"state", json::object()}},
                          json{{"steps", "all done"}}}) {
    const auto v = validate_answer(bad, task(), previous);
    CHECK(v.refused);
    REQUIRE(v.rejected.size() == 1);
    CHECK(v.evidence.empty());
    CHECK(v.belief.to_json() == previous.to_json());
  }
  CHECK(validate_answer(json::array(), task(), previous).rejected[0] == ": found array, expected a JSON object");
  CHECK(validate_answer(json{{"state", json::object()}}, task(), previous).rejected[0] ==
        "/steps: missing, expected an object step id -> status");
}

TEST_CASE("intent answer: the schema names every step and variable and requires them all") {
  const json s = aura::intent::answer_schema(task());
  CHECK(s["additionalProperties"] == false);
  CHECK(s["properties"]["steps"]["required"].size() == task().steps.size());
  CHECK(s["properties"]["state"]["required"].size() == task().variables.size());
  CHECK(s["properties"]["state"]["properties"]["layers_placed"]["maximum"] == 4.0);
  CHECK(s["properties"]["state"]["properties"]["current_phase"]["enum"].size() == 5);
  CHECK(s["properties"]["current_action"]["enum"].back() == "idle");
  CHECK(s["properties"]["next_action"]["enum"].back() == "none");
}
