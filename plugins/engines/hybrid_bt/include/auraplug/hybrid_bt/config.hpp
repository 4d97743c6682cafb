// auraplug/hybrid_bt/config.hpp -- the engine's configuration (workflow_config.decision_engine).
//
// The host merges workflow_config.decision_engine.mode into the config as "mode"; every
// other key is the engine's own (docs/decision-engine.md, "Configuration"):
//   {"mode": "hybrid|bt-only|llm-only",
//    "model_endpoint": "default",            host model endpoint name (x-aura-endpoint)
//    "max_attempts": 1,                      runs of a skill before it is never dispatched again
//    "goal_retry_s": 5,                      hybrid: seconds between goal-driven model calls
//                                            while nothing changed (docs/decision-engine.md)
//    "goal_after_steps": ["observe_scene"],  DAG steps completed before the goal is pursued
//    "intent": {"source": "intent",          evidence source whose report gates the check
//               "confidence_field": "...",   state variable with the intent confidence
//               "fallback_on_low_confidence": true},
//    "active_work": {"condition": "expr",    when it holds the human is actively working
//                    "held_objects": true},  a skill touching an object a human holds waits
//    "planner": {"use": "fallback",          goal moves without a model (planner.hpp): "off",
//                                            "fallback" (bt-only; hybrid when no model answers)
//                                            or "first" (hybrid: the planner, not the model)
//                "referee": true,            hybrid: refuse a model move that cannot reach the goal
//                "max_depth": 16, "max_expansions": 20000},  the search's limits
//    "affordance": {"gate": true}}           refuse a skill the affordance monitor marks
//                                            infeasible (extensions.affordance); default: on
//                                            when workflow_config enables an affordance monitor
// Unknown keys are errors unless they start with "x-". parse_engine_config() validates
// against engine_config_schema() and throws aura::DiagnosticError naming the pointer.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

namespace aura::hybrid_bt {

enum class Mode { hybrid, bt_only, llm_only };
enum class PlannerUse { off, fallback, first };
const char* to_string(Mode mode);  // "hybrid", "bt-only", "llm-only"
std::optional<Mode> mode_from_string(std::string_view text);

struct EngineConfig {
  Mode mode = Mode::hybrid;
  std::string model_endpoint;           // empty: the host's default endpoint
  int max_attempts = 1;                 // >= 1
  double goal_retry_s = 5.0;            // >= 0
  std::vector<std::string> goal_after_steps;  // DAG node ids (checked when the tree is compiled)
  std::string intent_source = "intent";
  std::string intent_confidence_field;  // empty: predicted_next_action_confidence when declared
  bool fallback_on_low_confidence = true;
  std::string active_work_condition;    // empty: none (expression text, bound at compile)
  bool held_objects_block = true;
  PlannerUse planner_use = PlannerUse::fallback;
  bool planner_referee = true;
  int planner_max_depth = 16;
  int planner_max_expansions = 20000;
  std::optional<bool> affordance_gate;  // unset: on iff an affordance monitor is enabled (compile_tree)
};

// The JSON Schema the plugin publishes (config_schema) and validates against.
const char* engine_config_schema();

// `where` names the config in diagnostics (a file or "decision_engine config").
// Throws aura::DiagnosticError listing every problem.
EngineConfig parse_engine_config(const nlohmann::json& config, const std::string& where);

}  // namespace aura::hybrid_bt
