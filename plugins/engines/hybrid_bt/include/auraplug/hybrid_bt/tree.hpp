// auraplug/hybrid_bt/tree.hpp -- the behaviour tree compiled from a task (paper §3.5.2).
//
// compile_tree() turns a loaded task and the engine config into a priority selector:
//   1 safety     one leaf per profile safety rule (ABORT or the rule's decision)
//   2 reactive   one leaf per reactive rule (gesture, utterance, timer, event), then
//                reactive:action_mapping when action_mapping names plain skills (an
//                utterance naming a mapped phrase runs its skill; interruption.hpp)
//   3 dispatch   one leaf per skill with trigger_after_steps; two or more eligible = conflict
//   4 fallback   the model (hybrid) or a clarifying question (bt-only), taken on a
//                conflict, an unhandled gesture/utterance or low intent confidence
//   5 idle       COMPLETE_TASK once a terminal step is completed, else WAIT
// In llm-only mode the tree is safety, then the model for every other decision.
// The tree is a value that shares the task (std::shared_ptr<const Task>); its leaves
// point into that task. tree_to_text() / tree_to_dot() print it (aura-host --tree).
// How many nodes a tick visited follows from this structure and where the tick stopped
// (TickPath): a branch's leaves are ticked in order until one decides.
#pragma once

#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "auraplug/hybrid_bt/config.hpp"
#include "auraplug/hybrid_bt/decision.hpp"
#include "auraplug/hybrid_bt/interruption.hpp"
#include "aura/task/skill_gates.hpp"
#include "aura/task/task.hpp"

namespace aura::hybrid_bt {

struct SafetyLeaf {
  const task::SafetyRule* rule = nullptr;
  std::string label;  // "safety:<id>" (trace and decision source)
  DecisionType decision = DecisionType::abort;
};

struct SkillLeaf {
  const task::Skill* skill = nullptr;
  std::string label;                         // "auto:<id>"
  std::vector<std::string> touched_objects;  // scene objects named by parameters or effects, sorted
  nlohmann::json target;                     // the skill's parameters; null when none
  // A template whose parameters are all object / region / location kinds: each binding of
  // them (up to kMaxInstances, else none) as an instance. The engine's gates pass such a
  // template while some instance's preconditions hold.
  std::vector<task::Skill> instances;
  bool serves_goal = false;  // an effect (of the skill or an instance) writes a field the profile goal reads
};

inline constexpr std::size_t kMaxInstances = 512;

struct ReactiveLeaf {
  const task::ReactiveRule* rule = nullptr;
  std::string label;                  // "reactive:<id>"
  std::string absent;                 // event rules: the trace text when no event matches
  DecisionType decision = DecisionType::wait;
  std::vector<std::string> keywords;  // utterance rules: lower-case alternatives of `match` (split on '|')
  std::size_t skill = 0;              // EXECUTE_ACTION: index into CompiledTree::skills
  nlohmann::json target;              // EXECUTE_ACTION: skill parameters overridden by the rule's
};

// The branches of the root selector, in priority order (model: llm-only's one leaf).
enum class Branch { safety, model, reactive, dispatch, fallback, idle };

// Where one tick stopped: the branch that decided and, for safety and reactive, the index
// of the deciding leaf. dispatch_leaves is false when the dispatch branch's robot-idle
// check failed, so none of its leaves was ticked.
struct TickPath {
  Branch decided = Branch::idle;
  std::size_t leaf = 0;
  bool dispatch_leaves = true;
};

struct CompiledTree {
  std::shared_ptr<const task::Task> task;
  EngineConfig config;
  std::vector<SafetyLeaf> safety;
  std::vector<ReactiveLeaf> reactive;
  std::vector<SkillLeaf> skills;      // the whole catalog, in file order (model candidates)
  std::vector<std::size_t> dispatch;  // indices into skills: the automatic-dispatch leaves
  std::vector<std::string> human_agents;
  std::vector<std::string> terminal_steps;
  std::optional<task::Expression> active_work;  // bound config.active_work_condition
  std::string intent_confidence_field;          // empty: no low-confidence check
  double confidence_threshold = 0.5;
  bool has_timers = false;
  // The affordance gate (config "affordance.gate"; unset: on iff workflow_config enables a
  // monitor of plugin "affordance"): a skill the monitor's latest verdict marks infeasible
  // is refused by the gates and left out of the model's candidates.
  bool affordance_gate = false;
  // action_mapping keys as utterance phrases (interruption.hpp); when there are any, the
  // reactive branch ends with the leaf reactive:action_mapping (not in llm-only).
  std::vector<MappedPhrase> phrases;

  const SkillLeaf* find_skill(std::string_view id) const;
  // A skill id, or an abstract action the profile's action_mapping maps to a skill id.
  const SkillLeaf* find_action(std::string_view name) const;
  std::size_t node_count() const;  // every node of the printed tree
  // The nodes a tick that stopped at `path` ticked: the root, every branch it entered and
  // the leaves each of them reached.
  std::size_t nodes_visited(const TickPath& path) const;
};

// A template skill: it declares parameter_kinds and is no instance; the model may run it
// with arguments it chooses (the engine instantiates and checks them). (aura/task/skill_gates.hpp)
using task::is_template;

// A skill's bound arguments as the runtime records them: {name: value}, {} when none.
nlohmann::json bound_arguments(const task::Skill& skill);

// The scene objects a skill touches: those its parameters name and those its effects write.
using task::touched_objects;

// Throws aura::DiagnosticError when the config does not fit the task (an active_work
// condition that does not parse or bind, a confidence field that is no numeric variable).
CompiledTree compile_tree(std::shared_ptr<const task::Task> task, const EngineConfig& config);

// workflow_config enables a monitor of plugin "affordance" (the affordance gate's default).
bool affordance_monitor_enabled(const task::Task& task);

// Indented text, one node per line, with each leaf's condition and outcome.
std::string tree_to_text(const CompiledTree& tree);
// Graphviz DOT: the selector and its branches, leaves as boxes, edges in priority order.
std::string tree_to_dot(const CompiledTree& tree);

// What aura-host --tree needs: loads nothing, compiles `task` with the engine config
// found in its workflow_config (decision_engine.config with "mode" merged in; defaults
// when the task has no decision engine entry). Throws aura::DiagnosticError.
CompiledTree compile_task_tree(std::shared_ptr<const task::Task> task);

}  // namespace aura::hybrid_bt
