#include "auraplug/hybrid_bt/config.hpp"

#include <vector>

#include "aura/json/diagnostic.hpp"
#include "aura/json/schema.hpp"

namespace aura::hybrid_bt {

const char* to_string(Mode mode) {
  switch (mode) {
    case Mode::hybrid: return "hybrid";
    case Mode::bt_only: return "bt-only";
    case Mode::llm_only: return "llm-only";
  }
  return "hybrid";
}

std::optional<Mode> mode_from_string(std::string_view text) {
  if (text == "hybrid") return Mode::hybrid;
  if (text == "bt-only") return Mode::bt_only;
  if (text == "llm-only") return Mode::llm_only;
  return std::nullopt;
}

const char* engine_config_schema() {
  return R"schema({
  "$schema": "https://json-schema.org/draft/2020-12/schema",
  "title": "hybrid_bt decision engine config",
  "type": "object",
  "properties": {
    "mode": {"enum": ["hybrid", "bt-only", "llm-only"]},
    "model_endpoint": {"type": "string", "minLength": 1},
    "max_attempts": {"type": "integer", "minimum": 1, "maximum": 100},
    "goal_retry_s": {"type": "number", "minimum": 0},
    "goal_after_steps": {"type": "array", "items": {"type": "string", "minLength": 1}},
    "intent": {
      "type": "object",
      "properties": {
        "source": {"type": "string", "minLength": 1},
        "confidence_field": {"type": "string", "minLength": 1},
        "fallback_on_low_confidence": {"type": "boolean"}
      },
      "patternProperties": {"^x-": true},
      "additionalProperties": false
    },
    "active_work": {
      "type": "object",
      "properties": {
        "condition": {"type": "string", "minLength": 1},
        "held_objects": {"type": "boolean"}
      },
      "patternProperties": {"^x-": true},
      "additionalProperties": false
    },
    "planner": {
      "type": "object",
      "properties": {
        "use": {"enum": ["off", "fallback", "first"]},
        "referee": {"type": "boolean"},
        "max_depth": {"type": "integer", "minimum": 1, "maximum": 256},
        "max_expansions": {"type": "integer", "minimum": 1, "maximum": 10000000}
      },
      "patternProperties": {"^x-": true},
      "additionalProperties": false
    },
    "affordance": {
      "type": "object",
      "properties": {"gate": {"type": "boolean"}},
      "patternProperties": {"^x-": true},
      "additionalProperties": false
    }
  },
  "patternProperties": {"^x-": true},
  "additionalProperties": false
})schema";
}

namespace {

const aura::json::Schema& compiled_schema() {
  static const aura::json::Schema schema = aura::json::Schema::compile(nlohmann::json::parse(engine_config_schema()));
  return schema;
}

}  // namespace

EngineConfig parse_engine_config(const nlohmann::json& config, const std::string& where) {
  std::vector<Diagnostic> problems;
  for (const auto& error : compiled_schema().validate(config)) {
    Diagnostic d;
    d.file = where;
    d.pointer = error.pointer;
    d.message = error.message;
    problems.push_back(std::move(d));
  }
  if (!problems.empty()) throw DiagnosticError(std::move(problems));

  EngineConfig out;
  if (auto it = config.find("mode"); it != config.end()) out.mode = *mode_from_string(it->get<std::string>());
  if (auto it = config.find("model_endpoint"); it != config.end()) out.model_endpoint = it->get<std::string>();
  if (auto it = config.find("max_attempts"); it != config.end()) out.max_attempts = it->get<int>();
  if (auto it = config.find("goal_retry_s"); it != config.end()) out.goal_retry_s = it->get<double>();
  if (auto it = config.find("goal_after_steps"); it != config.end()) out.goal_after_steps = it->get<std::vector<std::string>>();
  if (auto intent = config.find("intent"); intent != config.end()) {
    out.intent_source = intent->value("source", out.intent_source);
    out.intent_confidence_field = intent->value("confidence_field", out.intent_confidence_field);
    out.fallback_on_low_confidence = intent->value("fallback_on_low_confidence", out.fallback_on_low_confidence);
  }
  if (auto work = config.find("active_work"); work != config.end()) {
    out.active_work_condition = work->value("condition", out.active_work_condition);
    out.held_objects_block = work->value("held_objects", out.held_objects_block);
  }
  if (auto planner = config.find("planner"); planner != config.end()) {
    const std::string use = planner->value("use", std::string("fallback"));
    out.planner_use = use == "off" ? PlannerUse::off : use == "first" ? PlannerUse::first : PlannerUse::fallback;
    out.planner_referee = planner->value("referee", out.planner_referee);
    out.planner_max_depth = planner->value("max_depth", out.planner_max_depth);
    out.planner_max_expansions = planner->value("max_expansions", out.planner_max_expansions);
  }
  if (auto affordance = config.find("affordance"); affordance != config.end()) {
    if (auto gate = affordance->find("gate"); gate != affordance->end()) out.affordance_gate = gate->get<bool>();
  }
  return out;
}

}  // namespace aura::hybrid_bt
