// The model path: the request built for the host's model service, and answers that are
// malformed, outside the catalog or unsafe never reaching the robot.
#include <catch2/catch.hpp>

#include <stdexcept>
#include <string>
#include <vector>

#include "auraplug/hybrid_bt/model_prompt.hpp"
#include "engine_support.hpp"

using aura::hybrid_bt::DecisionType;
using aura::hybrid_bt::Engine;
using aura::hybrid_bt::Mode;
using engine_test::answer;
using engine_test::completion;
using engine_test::skill_status;
using engine_test::steps_done;
using json = nlohmann::json;

namespace {

const std::vector<json> kConflict = {
    steps_done({"start", "place_cup_on_scale", "add_resin", "add_hardener"}),
    {{"state", {{"resin_added", true}}}},
    {{"objects", {{"resin_bottle", {{"location", "workplace"}}}}}},
    skill_status("move_resin_to_workplace", "succeeded"),
};

bool trace_has(const aura::hybrid_bt::Decision& decision, const std::string& text) {
  for (const auto& line : decision.trace)
    if (line.find(text) != std::string::npos) return true;
  return false;
}

aura::hybrid_bt::Decision decide_with(const std::string& body, Mode mode = Mode::hybrid,
                                      const std::vector<json>& patches = kConflict) {
  engine_test::FakeModel model;
  model.reply = [body](const json&) { return body; };
  Engine engine(engine_test::tree(mode), model.chat());
  return engine.decide(engine_test::snapshot(patches));
}

}  // namespace

TEST_CASE("the conflict request carries SOP, candidates, world and a response schema", "[engine][model]") {
  engine_test::FakeModel model;
  model.reply = [](const json&) { return answer("EXECUTE_ACTION", "move_hardener_to_workplace"); };
  Engine engine(engine_test::tree(Mode::hybrid, {{"model_endpoint", "planner"}}), model.chat());
  const auto decision = engine.decide(engine_test::snapshot(kConflict));
  REQUIRE(model.requests.size() == 1);
  CHECK(engine.model_calls() == 1);
  const json& request = model.requests[0];
  CHECK_FALSE(request.contains("model"));  // the integrator's endpoint decides the model
  CHECK(request["x-aura-endpoint"] == "planner");
  REQUIRE(request["messages"].size() == 2);
  CHECK(request["messages"][0]["role"] == "system");
  CHECK(request["messages"][0]["content"].get<std::string>().find("Put the cup on the scale") != std::string::npos);
  const json user = json::parse(request["messages"][1]["content"].get<std::string>());
  CHECK(user["situation"]["why"] == "conflict");
  REQUIRE(user["candidates"].size() == 2);
  CHECK(user["candidates"][0]["id"] == "move_hardener_to_workplace");
  CHECK(user["candidates"][1]["id"] == "return_resin_to_storage");
  CHECK(user["world"]["objects"]["resin_bottle"]["location"] == "workplace");
  CHECK(user["world"]["skill_runs"]["move_resin_to_workplace"]["status"] == "succeeded");
  CHECK(request["response_format"]["type"] == "json_schema");
  // Strict subset: every member required; neither candidate takes parameters, so null.
  const json& schema = request["response_format"]["json_schema"]["schema"];
  CHECK(request["response_format"]["json_schema"]["strict"] == true);
  CHECK(schema["required"] == json{"decision", "action", "message", "confidence", "reason", "parameters"});
  CHECK(schema["properties"]["parameters"] == json{{"type", "null"}});
  CHECK(schema["additionalProperties"] == false);
  CHECK(decision.type == DecisionType::execute_action);
  CHECK(decision.action == "move_hardener_to_workplace");
  CHECK(decision.confidence == Approx(0.8));
  CHECK(decision.target["item"] == "hardener_bottle");
}

TEST_CASE("malformed or unsafe answers never reach the robot", "[engine][model]") {
  struct Bad {
    std::string name;
    std::string body;
    std::string reason;
  };
  const std::vector<Bad> cases = {
      {"body is not JSON", "<html>502</html>", "the response body is not JSON"},
      {"no choices", R"({"choices": []})", "/choices: missing or empty"},
      {"content is prose", completion("I think the robot should bring the hardener."), "content: not JSON"},
      {"unknown decision type", answer("DANCE", nullptr), "answer /decision"},
      {"ABORT is not the model's to give", answer("ABORT", nullptr), "answer /decision"},
      {"missing field", completion(R"({"decision": "WAIT", "action": null, "message": "", "confidence": 0.5})"),
       "reason"},
      {"extra field", completion(R"({"decision": "WAIT", "action": null, "message": "", "confidence": 0.5, "reason": "", "speed": 9})"),
       "speed"},
      {"confidence out of range", answer("WAIT", nullptr, "", 1.5), "answer /confidence"},
      {"EXECUTE_ACTION without an action", answer("EXECUTE_ACTION", nullptr), "expected a skill id"},
      {"SPEAK without text", answer("SPEAK", nullptr, ""), "expected the text to say"},
      {"outside the catalog", answer("EXECUTE_ACTION", "launch_rocket"), "\"launch_rocket\" is not in the skill catalog"},
      {"a skill that already ran", answer("EXECUTE_ACTION", "move_resin_to_workplace"),
       "move_resin_to_workplace ✗ already ran"},
      {"a skill that is feasible but not a candidate", answer("EXECUTE_ACTION", "hand_over_roller"),
       "hand_over_roller is not one of the candidates"},
      {"a refusal", json({{"choices", {{{"message", {{"role", "assistant"}, {"content", nullptr}, {"refusal", "no"}}}}}}}).dump(),
       "the model refused"},
  };
  for (const auto& c : cases) {
    DYNAMIC_SECTION(c.name) {
      const auto decision = decide_with(c.body);
      INFO(decision.to_json(false).dump(2));
      CHECK(decision.type == DecisionType::wait);
      CHECK(decision.action.empty());
      CHECK(decision.target.is_null());
      CHECK(decision.confidence == 0.0);
      CHECK(decision.message.find(c.reason) != std::string::npos);
      CHECK(trace_has(decision, "fallback:llm ✗ conflict"));
    }
  }
}

TEST_CASE("an unsafe answer: the skill's gate fails at the time of the answer", "[engine][model]") {
  // An unhandled utterance while the robot is idle, but the model picks a skill whose
  // trigger steps are not done (a DAG violation).
  const auto decision = decide_with(answer("EXECUTE_ACTION", "consolidate_with_roller_force"), Mode::hybrid,
                                    {{{"events", {{{"type", "utterance"}, {"text", "do something"}}}}}});
  CHECK(decision.type == DecisionType::wait);
  CHECK(decision.message.find("consolidate_with_roller_force ✗ trigger place_layers pending") != std::string::npos);
}

TEST_CASE("a failing model service gives WAIT with the reason", "[engine][model]") {
  engine_test::FakeModel model;
  model.reply = [](const json&) -> std::string { throw std::runtime_error("model_chat failed with status 1"); };
  Engine engine(engine_test::tree(Mode::hybrid), model.chat());
  const auto decision = engine.decide(engine_test::snapshot(kConflict));
  CHECK(decision.type == DecisionType::wait);
  CHECK(decision.message == "model answer refused: model call failed: model_chat failed with status 1");
  Engine without(engine_test::tree(Mode::hybrid));
  CHECK(without.decide(engine_test::snapshot(kConflict)).message == "model answer refused: no model service");
}

TEST_CASE("a fenced answer and a SPEAK answer are accepted", "[engine][model]") {
  const std::string fenced = completion(
      "```json\n{\"decision\": \"EXECUTE_ACTION\", \"action\": \"return_resin_to_storage\", \"message\": \"\", "
      "\"confidence\": 0.7, \"reason\": \"resin is done\"}\n```");
  const auto decision = decide_with(fenced);
  CHECK(decision.type == DecisionType::execute_action);
  CHECK(decision.action == "return_resin_to_storage");
  CHECK(trace_has(decision, "model → EXECUTE_ACTION return_resin_to_storage (0.70): resin is done; return_resin_to_storage ✓"));
  const auto speak = decide_with(answer("ASK_HUMAN", nullptr, "Hardener first, or resin back?", 0.6));
  CHECK(speak.type == DecisionType::ask_human);
  CHECK(speak.message == "Hardener first, or resin back?");
  CHECK(speak.confidence == Approx(0.6));
}

TEST_CASE("llm-only: every decision from the model, restricted to the catalog", "[engine][model]") {
  engine_test::FakeModel model;
  std::string next = answer("EXECUTE_ACTION", "move_resin_to_workplace");
  model.reply = [&next](const json&) { return next; };
  Engine engine(engine_test::tree(Mode::llm_only), model.chat());
  const json cup = steps_done({"start", "place_cup_on_scale"});

  const auto chosen = engine.decide(engine_test::snapshot({cup}));
  CHECK(chosen.type == DecisionType::execute_action);
  CHECK(chosen.source == "llm");
  REQUIRE(model.requests.size() == 1);
  const json user = json::parse(model.requests[0]["messages"][1]["content"].get<std::string>());
  CHECK(user["situation"]["why"] == "llm_only");
  std::vector<std::string> candidates;
  for (const auto& c : user["candidates"]) candidates.push_back(c["id"]);
  CHECK(candidates == std::vector<std::string>{"move_resin_to_workplace", "hand_over_roller"});

  next = answer("EXECUTE_ACTION", "make_coffee");
  const auto outside = engine.decide(engine_test::snapshot({cup}));
  CHECK(outside.type == DecisionType::wait);
  CHECK(outside.message == "model answer refused: \"make_coffee\" is not in the skill catalog");

  next = answer("WAIT", nullptr);
  CHECK(engine.decide(engine_test::snapshot({})).type == DecisionType::wait);
  CHECK(model.requests.size() == 3);

  // Safety is never delegated: no model call when a safety rule holds.
  const auto abort = engine.decide(engine_test::snapshot({{{"state", {{"ppe_compliant", false}}}}}));
  CHECK(abort.type == DecisionType::abort);
  CHECK(model.requests.size() == 3);
}

TEST_CASE("an answer naming an abstract action runs the skill action_mapping maps it to", "[engine][model]") {
  engine_test::FakeModel model;
  model.reply = [](const json&) { return answer("EXECUTE_ACTION", "bring_resin"); };
  Engine engine(engine_test::tree(Mode::llm_only), model.chat());
  const auto chosen = engine.decide(engine_test::snapshot({steps_done({"start", "place_cup_on_scale"})}));
  CHECK(chosen.type == DecisionType::execute_action);
  CHECK(chosen.action == "move_resin_to_workplace");
  INFO(json(chosen.trace).dump(1));
  CHECK(trace_has(chosen, "move_resin_to_workplace (the answer's \"bring_resin\", through action_mapping)"));

  // A name that is neither a skill nor a mapped action is still refused.
  model.reply = [](const json&) { return answer("EXECUTE_ACTION", "bring_coffee"); };
  const auto refused = engine.decide(engine_test::snapshot({steps_done({"start", "place_cup_on_scale"})}));
  CHECK(refused.type == DecisionType::wait);
  CHECK(refused.message == "model answer refused: \"bring_coffee\" is not in the skill catalog");
}

TEST_CASE("parse_model_answer reads choices[0].message.content", "[engine][model]") {
  const auto parsed = aura::hybrid_bt::parse_model_answer(answer("SPEAK", nullptr, "Hello", 0.4, "greet"));
  REQUIRE(parsed.answer);
  CHECK(parsed.answer->type == DecisionType::speak);
  CHECK(parsed.answer->message == "Hello");
  CHECK(parsed.answer->reason == "greet");
  CHECK_FALSE(aura::hybrid_bt::parse_model_answer("[1, 2]").answer);
  CHECK(aura::hybrid_bt::parse_model_answer("[1, 2]").error == "the response body is array, expected an object");
}
