#include "auraplug/hybrid_bt/model_prompt.hpp"

#include <map>
#include <set>

#include "aura/json/schema.hpp"
#include "auraplug/hybrid_bt/gates.hpp"

namespace aura::hybrid_bt {

const char* to_string(ModelReason reason) {
  switch (reason) {
    case ModelReason::conflict: return "conflict";
    case ModelReason::unhandled_gesture: return "unhandled_gesture";
    case ModelReason::unhandled_utterance: return "unhandled_utterance";
    case ModelReason::low_confidence: return "low_confidence";
    case ModelReason::goal: return "goal";
    case ModelReason::every_decision: return "llm_only";
  }
  return "llm_only";
}

const nlohmann::json& answer_schema() {
  static const nlohmann::json schema = nlohmann::json::parse(R"schema({
    "type": "object",
    "required": ["decision", "action", "message", "confidence", "reason"],
    "properties": {
      "decision": {"enum": ["WAIT", "EXECUTE_ACTION", "ASK_HUMAN", "SPEAK"]},
      "action": {"type": ["string", "null"]},
      "message": {"type": "string"},
      "confidence": {"type": "number", "minimum": 0, "maximum": 1},
      "reason": {"type": "string"},
      "parameters": {
        "type": ["object", "null"],
        "additionalProperties": {"type": ["string", "number", "boolean", "null"]}
      }
    },
    "additionalProperties": false
  })schema");
  return schema;
}

namespace {

const char* kPrinciples =
    "Principles, in order: (1) safety first; (2) do not interfere while the human is actively working unless "
    "asked; (3) help proactively when it is useful or the human seems stuck; (4) ask rather than guess; "
    "(5) respect the order of the steps and never repeat an action that is done or running.";

const char* kAnswerFormat =
    "Answer with one JSON object and nothing else: {\"decision\": \"WAIT\" | \"EXECUTE_ACTION\" | \"ASK_HUMAN\" | "
    "\"SPEAK\", \"action\": a candidate skill id for EXECUTE_ACTION, otherwise null, \"message\": what to say to "
    "the human (required for ASK_HUMAN and SPEAK, else \"\"), \"confidence\": 0..1, \"reason\": one sentence, "
    "\"parameters\": for a candidate with parameter_kinds, an object giving every parameter a value from "
    "\"values\" of its kind (its preconditions, with the values put in, must hold now; never a set listed in its "
    "\"failed_arguments\"), otherwise omit it or null}. "
    "Only the listed candidate skills can be executed now.";

std::string system_prompt(const CompiledTree& tree) {
  const auto& task = *tree.task;
  std::string out = "You decide what a collaborative robot does next while a person performs a procedure (task \"" +
                    task.name + "\").\n";
  if (!task.profile.sop.empty()) out += "Standard operating procedure:\n" + task.profile.sop + "\n";
  if (task.profile.goal) out += "Goal: " + task.profile.goal->description + "\n";
  out += kPrinciples;
  out += "\n";
  out += kAnswerFormat;
  return out;
}

nlohmann::json world_summary(const CompiledTree& tree, const SnapshotView& view) {
  const auto& task = *tree.task;
  const auto& snapshot = view.json();
  nlohmann::json out = nlohmann::json::object();
  out["t"] = view.t();
  out["robot_status"] = std::string(view.robot_status());
  if (auto it = snapshot.find("state"); it != snapshot.end()) out["state"] = *it;
  nlohmann::json objects = nlohmann::json::object();
  if (auto it = snapshot.find("objects"); it != snapshot.end() && it->is_object()) {
    for (const auto& [id, object] : it->items()) {
      nlohmann::json entry = object;
      if (entry.is_object()) entry.erase("class");
      objects[id] = std::move(entry);
    }
  }
  out["objects"] = std::move(objects);
  nlohmann::json steps = nlohmann::json::array();
  for (const auto& node : task.dag.nodes) {
    const std::string_view status = view.step(node.id);
    steps.push_back({{"id", node.id}, {"description", node.description}, {"status", status.empty() ? "unknown" : std::string(status)}});
  }
  out["steps"] = std::move(steps);
  nlohmann::json events = nlohmann::json::array();
  for (const auto& event : view.events()) {
    if (!event.is_object()) continue;
    nlohmann::json entry = event;
    entry.erase("source");
    entry.erase("cycle");
    events.push_back(std::move(entry));
  }
  out["events"] = std::move(events);
  nlohmann::json runs = nlohmann::json::object();
  for (const auto& leaf : tree.skills) {
    const SkillRun run = view.skill_run(leaf.skill->id);
    if (!run.status.empty()) runs[leaf.skill->id] = {{"status", std::string(run.status)}, {"runs", run.runs}};
  }
  out["skill_runs"] = std::move(runs);
  return out;
}

// The ids a parameter of `kind` may name; empty for free kinds (string, number, ...).
std::vector<std::string> kind_values(const task::Task& task, task::ParameterKind kind) {
  std::vector<std::string> out;
  switch (kind) {
    case task::ParameterKind::object:
      for (const auto& object : task.scene.objects) out.push_back(object.id);
      break;
    case task::ParameterKind::region:
      for (const auto& region : task.scene.regions) out.push_back(region.id);
      break;
    case task::ParameterKind::location: out = task.scene.location_values(); break;
    default: break;
  }
  return out;
}

}  // namespace

nlohmann::json request_answer_schema(const CompiledTree& tree, const std::vector<std::size_t>& candidates) {
  const auto& task = *tree.task;
  // Per parameter name over the candidates: the JSON types it may take, and the ids when
  // every kind it has is an id kind (object / region / location).
  struct Allowed {
    std::set<std::string> types;
    std::set<std::string> ids;
    bool free = false;
  };
  std::map<std::string, Allowed> allowed;
  for (std::size_t index : candidates) {
    const auto& skill = *tree.skills.at(index).skill;
    for (const auto& [name, kind] : skill.parameter_kinds) {
      Allowed& a = allowed[name];
      const auto ids = kind_values(task, kind);
      if (!ids.empty()) {
        a.ids.insert(ids.begin(), ids.end());
        a.types.insert("string");
      } else {
        a.free = true;
        a.types.insert(kind == task::ParameterKind::string    ? "string"
                       : kind == task::ParameterKind::boolean ? "boolean"
                       : kind == task::ParameterKind::integer ? "integer"
                                                              : "number");
      }
    }
  }
  nlohmann::json schema = answer_schema();
  schema["required"].push_back("parameters");
  if (allowed.empty()) {
    schema["properties"]["parameters"] = {{"type", "null"}};
    return schema;
  }
  nlohmann::json properties = nlohmann::json::object();
  nlohmann::json required = nlohmann::json::array();
  for (const auto& [name, a] : allowed) {
    if (a.free) {
      nlohmann::json types = a.types;
      types.push_back("null");
      properties[name] = {{"type", std::move(types)}};
    } else {
      nlohmann::json ids = a.ids;
      ids.push_back(nullptr);
      properties[name] = {{"enum", std::move(ids)}};
    }
    required.push_back(name);
  }
  schema["properties"]["parameters"] = {{"type", {"object", "null"}},
                                        {"properties", std::move(properties)},
                                        {"required", std::move(required)},
                                        {"additionalProperties", false}};
  return schema;
}

nlohmann::json build_model_request(const CompiledTree& tree, const SnapshotView& view, const ModelSituation& situation) {
  const auto& task = *tree.task;
  // The gates left out what the affordance monitor marks infeasible; a situation built
  // elsewhere is held to the same (the model never sees an infeasible candidate).
  std::vector<std::size_t> offered;
  for (std::size_t index : situation.candidates)
    if (!tree.affordance_gate || !affordance_reasons(view, *tree.skills.at(index).skill)) offered.push_back(index);
  nlohmann::json candidates = nlohmann::json::array();
  nlohmann::json values = nlohmann::json::object();
  for (std::size_t index : offered) {
    const auto& skill = *tree.skills.at(index).skill;
    nlohmann::json entry = {{"id", skill.id}, {"category", skill.category}, {"description", skill.description}};
    if (is_template(skill)) {
      nlohmann::json kinds = nlohmann::json::object();
      for (const auto& [name, kind] : skill.parameter_kinds) {
        kinds[name] = task::to_string(kind);
        const auto ids = kind_values(task, kind);
        if (!ids.empty()) values[task::to_string(kind)] = ids;
      }
      entry["parameter_kinds"] = std::move(kinds);
      if (auto pre = skill.definition.find("preconditions"); pre != skill.definition.end()) entry["preconditions"] = *pre;
      // Argument sets that failed max_attempts runs: the engine refuses them now.
      nlohmann::json failed = nlohmann::json::array();
      for (const auto& instance : tree.skills.at(index).instances)
        if (view.argument_failures(skill.id, instance.parameters) >= tree.config.max_attempts)
          failed.push_back(bound_arguments(instance));
      if (!failed.empty()) entry["failed_arguments"] = std::move(failed);
    }
    candidates.push_back(std::move(entry));
  }
  nlohmann::json user = nlohmann::json::object();
  user["situation"] = {{"why", to_string(situation.reason)}, {"detail", situation.detail}, {"asked_by_human", situation.asked_by_human}};
  if (situation.answer)
    user["dialogue"] = {{"question", situation.answer->question},
                        {"answer", situation.answer->text},
                        {"note", "the person's answer to the robot's question: choose the candidate it means, "
                                 "or WAIT if it names none of them"}};
  if (task.profile.goal) {
    const task::Evaluation achieved = task.profile.goal->achieved.evaluate(view);
    user["goal"] = {{"description", task.profile.goal->description}, {"achieved", achieved.holds}};
  }
  user["candidates"] = std::move(candidates);
  if (!values.empty()) user["values"] = std::move(values);
  user["world"] = world_summary(tree, view);

  nlohmann::json request = nlohmann::json::object();
  request["messages"] = nlohmann::json::array({
      {{"role", "system"}, {"content", system_prompt(tree)}},
      {{"role", "user"}, {"content", user.dump()}},
  });
  request["response_format"] = {{"type", "json_schema"},
                                {"json_schema", {{"name", "aura_decision"},
                                                 {"strict", true},
                                                 {"schema", request_answer_schema(tree, offered)}}}};
  if (!tree.config.model_endpoint.empty()) request["x-aura-endpoint"] = tree.config.model_endpoint;
  return request;
}

namespace {

// The JSON inside an optional ``` fence (``` or ```json), trimmed.
std::string_view unfence(std::string_view text) {
  auto trim = [](std::string_view s) {
    while (!s.empty() && (s.front() == ' ' || s.front() == '\n' || s.front() == '\r' || s.front() == '\t')) s.remove_prefix(1);
    while (!s.empty() && (s.back() == ' ' || s.back() == '\n' || s.back() == '\r' || s.back() == '\t')) s.remove_suffix(1);
    return s;
  };
  text = trim(text);
  if (text.substr(0, 3) != "```") return text;
  const auto newline = text.find('\n');
  if (newline == std::string_view::npos) return text;
  std::string_view inner = text.substr(newline + 1);
  inner = trim(inner);
  if (inner.size() >= 3 && inner.substr(inner.size() - 3) == "```") inner.remove_suffix(3);
  return trim(inner);
}

const aura::json::Schema& compiled_answer_schema() {
  static const aura::json::Schema schema = aura::json::Schema::compile(answer_schema());
  return schema;
}

ParsedAnswer failure(std::string error) {
  ParsedAnswer out;
  out.error = std::move(error);
  return out;
}

}  // namespace

ParsedAnswer parse_model_answer(std::string_view body) {
  const nlohmann::json response = nlohmann::json::parse(body, nullptr, /*allow_exceptions=*/false);
  if (response.is_discarded()) return failure("the response body is not JSON");
  if (!response.is_object()) return failure(std::string("the response body is ") + response.type_name() + ", expected an object");
  const auto choices = response.find("choices");
  if (choices == response.end() || !choices->is_array() || choices->empty())
    return failure("/choices: missing or empty, expected at least one choice");
  const auto& choice = (*choices)[0];
  const nlohmann::json* message = choice.is_object() && choice.contains("message") ? &choice["message"] : nullptr;
  if (!message || !message->is_object()) return failure("/choices/0/message: missing, expected an object");
  if (auto refusal = message->find("refusal"); refusal != message->end() && refusal->is_string() && !refusal->get_ref<const std::string&>().empty())
    return failure("/choices/0/message/refusal: the model refused: " + refusal->get<std::string>());
  const auto content = message->find("content");
  if (content == message->end() || !content->is_string())
    return failure("/choices/0/message/content: missing or not a string, expected the JSON answer");

  const nlohmann::json answer = nlohmann::json::parse(unfence(content->get_ref<const std::string&>()), nullptr, false);
  if (answer.is_discarded()) return failure("/choices/0/message/content: not JSON, expected the answer object");
  const auto errors = compiled_answer_schema().validate(answer);
  if (!errors.empty()) {
    std::string text = "answer";
    for (std::size_t i = 0; i < errors.size(); ++i) {
      text += i ? "; " : " ";
      text += (errors[i].pointer.empty() ? std::string("/") : errors[i].pointer) + ": " + errors[i].message;
    }
    return failure(text);
  }

  ModelAnswer out;
  out.type = *decision_type_from_string(answer["decision"].get<std::string>());
  if (answer["action"].is_string()) out.action = answer["action"].get<std::string>();
  out.message = answer["message"].get<std::string>();
  out.confidence = answer["confidence"].get<double>();
  out.reason = answer["reason"].get<std::string>();
  if (auto it = answer.find("parameters"); it != answer.end() && it->is_object()) {
    for (const auto& [name, value] : it->items()) {
      if (!value.is_null()) out.parameters[name] = value;  // null: not a parameter of the chosen skill
    }
  }
  if (out.type != DecisionType::execute_action && !out.parameters.empty())
    return failure(std::string("answer /parameters: found arguments with ") + to_string(out.type) + ", expected them only with EXECUTE_ACTION");
  if (out.type == DecisionType::execute_action && out.action.empty())
    return failure("answer /action: found null or \"\" with EXECUTE_ACTION, expected a skill id");
  if ((out.type == DecisionType::ask_human || out.type == DecisionType::speak) && out.message.empty())
    return failure(std::string("answer /message: found \"\" with ") + to_string(out.type) + ", expected the text to say");
  ParsedAnswer parsed;
  parsed.answer = std::move(out);
  return parsed;
}

}  // namespace aura::hybrid_bt
