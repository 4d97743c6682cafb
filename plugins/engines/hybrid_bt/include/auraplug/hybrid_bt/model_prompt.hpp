// auraplug/hybrid_bt/model_prompt.hpp -- the model path of the engine: the request sent to the
// host's model service and the checking of its answer (docs/decision-engine.md, "Model").
//
// The request is an OpenAI-style chat body: a system message with the SOP, the decision
// principles and the answer format; a user message with the situation (why the model is
// asked), the candidate skills and a compact view of the snapshot; and a structured-output
// response_format whose schema is request_answer_schema(). The model service adds the model name.
// When the profile declares a goal, the request says what it is and whether it holds now; a
// template skill among the candidates (one with parameter_kinds) is listed with its kinds,
// its precondition template and the values each kind may take (scene object / region ids),
// and the answer names its arguments in "parameters". The engine checks them (engine.hpp).
// The answer is the content of choices[0].message.content, parsed as JSON (a ```json
// fence around it is tolerated) and validated against answer_schema(). parse_model_answer()
// never throws: a malformed body or answer comes back as an error text, so it can never
// reach the robot.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "auraplug/hybrid_bt/decision.hpp"
#include "auraplug/hybrid_bt/snapshot_view.hpp"
#include "auraplug/hybrid_bt/tree.hpp"

namespace aura::hybrid_bt {

enum class ModelReason { conflict, unhandled_gesture, unhandled_utterance, low_confidence, goal, every_decision };
const char* to_string(ModelReason reason);  // "conflict", "unhandled_gesture", ..., "goal", "llm_only"

// The person's words in answer to the robot's open question (extensions.dialogue).
struct DialogueAnswer {
  std::string question, text;
};

struct ModelSituation {
  ModelReason reason = ModelReason::every_decision;
  std::string detail;                  // "move_a, move_b both eligible", "utterance \"...\""
  std::vector<std::size_t> candidates;  // indices into CompiledTree::skills the answer may run
  bool asked_by_human = false;          // a gesture or utterance led here
  // A conflict's open question answered in words that name no candidate: the request
  // carries them ("dialogue": {"question", "answer"}) for the model to say which it means.
  std::optional<DialogueAnswer> answer;
};

// What an answer must satisfy: {"decision": WAIT|EXECUTE_ACTION|ASK_HUMAN|SPEAK,
//  "action": string|null, "message": string, "confidence": 0..1, "reason": string,
//  "parameters" (optional): {name: string|number|boolean|null} or null -- a template's
//  arguments; a null value (a parameter of another candidate) is dropped}
const nlohmann::json& answer_schema();

// The schema sent as response_format: answer_schema() narrowed to the candidates, in
// OpenAI's strict subset (every property required, additionalProperties false on every
// object). "parameters" lists every parameter of the candidate templates, each nullable
// and, for object / region / location kinds, one of the scene's ids; {"type": "null"}
// when no candidate takes parameters.
nlohmann::json request_answer_schema(const CompiledTree& tree, const std::vector<std::size_t>& candidates);

nlohmann::json build_model_request(const CompiledTree& tree, const SnapshotView& view, const ModelSituation& situation);

struct ModelAnswer {
  DecisionType type = DecisionType::wait;
  std::string action;  // EXECUTE_ACTION only
  nlohmann::json parameters = nlohmann::json::object();  // always an object; {} when absent or null
  std::string message;
  double confidence = 0.0;
  std::string reason;
};

struct ParsedAnswer {
  std::optional<ModelAnswer> answer;
  std::string error;  // set when answer is empty: what was wrong, with the JSON pointer
};

// `body` is the chat completion response body (JSON text).
ParsedAnswer parse_model_answer(std::string_view body);

}  // namespace aura::hybrid_bt
