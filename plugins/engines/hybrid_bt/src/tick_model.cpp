// The tick's fallback situations and its model path (tick.hpp).
#include <algorithm>
#include <exception>
#include <utility>

#include "aura/json/diagnostic.hpp"
#include "aura/task/loader.hpp"
#include "tick.hpp"

namespace aura::hybrid_bt {

// Why the fallback is taken, in order: a conflict, an unhandled utterance or gesture, low
// intent confidence, then (goal given: hybrid) the goal. The checks that found nothing
// leave their values in `confidence` and `goal` for the trace.
std::optional<ModelSituation> Tick::situation(const std::vector<std::size_t>& eligible, ConfidenceCheck& confidence,
                                              GoalCheck* goal) {
  if (eligible.size() > 1) {
    std::string detail;
    append_skill_ids(detail, tree_, eligible);
    detail += " eligible";
    return ModelSituation{ModelReason::conflict, std::move(detail), eligible, false, std::nullopt};
  }
  if (auto found = unhandled_event("utterance", ModelReason::unhandled_utterance)) return found;
  if (auto found = unhandled_event("gesture", ModelReason::unhandled_gesture)) return found;
  confidence = gates_.confidence();
  if (confidence.state == ConfidenceCheck::State::low) {
    std::string detail = tree_.intent_confidence_field + " == ";
    append_number(detail, confidence.confidence);
    detail += " < ";
    append_number(detail, confidence.threshold);
    return ModelSituation{ModelReason::low_confidence, std::move(detail), {}, false, std::nullopt};
  }
  if (!goal) return std::nullopt;
  *goal = gates_.goal(memory_.goal_asked_t);
  if (!goal->ask()) return std::nullopt;
  std::string detail = "goal not achieved: ";
  append_facts(detail, goal->achieved.facts);
  return ModelSituation{ModelReason::goal, std::move(detail), std::move(goal->candidates), false, std::nullopt};
}

std::optional<ModelSituation> Tick::unhandled_event(std::string_view type, ModelReason reason) const {
  const auto& events = view_.events();
  for (std::size_t i = 0; i < events.size(); ++i) {
    if (handled_[i] || event_string(events[i], "type") != type) continue;
    const std::string_view key = type == "utterance" ? "text" : "gesture";
    std::string detail = std::string(type) + " \"" + std::string(event_string(events[i], key)) + "\"";
    return ModelSituation{reason, std::move(detail), {}, true, std::nullopt};
  }
  return std::nullopt;
}

std::string Tick::clarifying_question(const ModelSituation& situation) const {
  switch (situation.reason) {
    case ModelReason::conflict: {
      std::string out = "I could do several things now: ";
      for (std::size_t i = 0; i < situation.candidates.size(); ++i) {
        const auto& skill = *tree_.skills[situation.candidates[i]].skill;
        if (i) out += i + 1 == situation.candidates.size() ? " or " : ", ";
        out += skill.description.empty() ? skill.id : skill.description + " (" + skill.id + ")";
      }
      return out + ". Which one should I do?";
    }
    case ModelReason::unhandled_utterance: return "I heard " + situation.detail.substr(situation.detail.find(' ') + 1) + ". What should I do?";
    case ModelReason::unhandled_gesture: return "I saw the " + situation.detail + ". What do you need?";
    case ModelReason::low_confidence: return "I am not sure which step you are on. What are you doing now?";
    case ModelReason::goal:
    case ModelReason::every_decision: break;
  }
  return "What should I do?";
}

void Tick::llm_only() {
  ModelSituation situation;
  situation.reason = ModelReason::every_decision;
  situation.detail = "llm-only mode";
  for (const auto& event : view_.events()) {
    const std::string_view type = event_string(event, "type");
    if (type == "utterance" || type == "gesture") situation.asked_by_human = true;
  }
  situation.candidates = gates_.feasible(situation.asked_by_human);
  ask_model(situation, "llm");
}

void Tick::refuse(std::string_view label, const ModelSituation& situation, const std::string& reason) {
  writer_.model_refused(label, situation, reason);
  decide(DecisionType::wait, std::string(label), "model answer refused: " + reason, 0.0);
}

void Tick::ask_model(const ModelSituation& situation, std::string_view label) {
  if (!chat_) return no_answer(label, situation, "no model service");
  std::string body;
  try {
    ++memory_.model_calls;
    body = chat_(build_model_request(tree_, view_, situation).dump());
  } catch (const std::exception& error) {
    return no_answer(label, situation, std::string("model call failed: ") + error.what());
  }
  memory_.goal_model_failed = false;
  const ParsedAnswer parsed = parse_model_answer(body);
  if (!parsed.answer) return refuse(label, situation, "malformed answer: " + parsed.error);
  ModelAnswer answer = *parsed.answer;
  if (situation.answer) answer.message = situation.answer->text;  // the dialogue records the person's words
  if (answer.type == DecisionType::execute_action) return run_answer(situation, answer, label);
  writer_.model_answered(label, situation, answer);
  decide(answer.type, std::string(label), answer.message, answer.confidence);
}

// An EXECUTE_ACTION answer: a catalog skill (a template bound to the answer's arguments)
// that passes the gates and is one of the candidates; anything else is refused.
void Tick::run_answer(const ModelSituation& situation, const ModelAnswer& answer, std::string_view label) {
  const SkillLeaf* leaf = tree_.find_action(answer.action);
  if (!leaf) return refuse(label, situation, "\"" + answer.action + "\" is not in the skill catalog");
  const auto index = static_cast<std::size_t>(leaf - tree_.skills.data());
  const bool mapped = leaf->skill->id != answer.action;  // an abstract action (action_mapping)
  // A template runs as its instance bound to the answer's arguments.
  std::optional<task::Skill> instance;
  SkillLeaf bound;
  std::string call = leaf->skill->id;
  if (is_template(*leaf->skill) || !answer.parameters.empty()) {
    std::string why;
    instance = instantiate(*leaf->skill, answer.parameters, why);
    if (!instance) return refuse(label, situation, answer.action + " with parameters " + answer.parameters.dump() + ": " + why);
    bound.skill = &*instance;
    bound.label = leaf->label;
    bound.touched_objects = touched_objects(*tree_.task, *instance);
    bound.target = bound_arguments(*instance);
    call = describe_call(*instance);
    leaf = &bound;
  }
  if (mapped) call.append(" (the answer's \"").append(answer.action).append("\", through action_mapping)");
  const GateResult gates = gates_.skill(*leaf, /*check_robot=*/true, situation.asked_by_human);
  if (!gates.passed()) {
    std::string reason = call;
    append_gates(reason, tree_, gates);
    return refuse(label, situation, reason);
  }
  if (std::find(situation.candidates.begin(), situation.candidates.end(), index) == situation.candidates.end())
    return refuse(label, situation, answer.action + " is not one of the candidates");
  if (const std::string why = referee(*leaf->skill); !why.empty()) return refuse(label, situation, call + ": " + why);
  writer_.model_executed(label, situation, answer, call, gates);
  decide(DecisionType::execute_action, std::string(label), answer.message, answer.confidence, leaf->skill, &leaf->target);
}

// `skill` bound to the model's arguments: every declared parameter given, each naming an
// existing object / region / location of its kind, no unknown key (task::instantiate_skill).
std::optional<task::Skill> Tick::instantiate(const task::Skill& skill, const nlohmann::json& parameters, std::string& why) const {
  if (!is_template(skill)) {
    why = "found arguments for a skill without parameter_kinds, expected none";
    return std::nullopt;
  }
  std::map<std::string, task::Value> arguments;
  for (const auto& [name, value] : parameters.items()) {
    auto converted = task::value_from_json(value);
    if (!converted) {
      why = "found " + value.dump() + " for \"" + name + "\", expected a string, number or boolean";
      return std::nullopt;
    }
    arguments.emplace(name, std::move(*converted));
  }
  try {
    return task::instantiate_skill(*tree_.task, skill.id, arguments);
  } catch (const DiagnosticError& error) {
    for (std::size_t i = 0; i < error.diagnostics().size(); ++i) {
      if (i) why += "; ";
      why += error.diagnostics()[i].message;
    }
    return std::nullopt;
  }
}

}  // namespace aura::hybrid_bt
