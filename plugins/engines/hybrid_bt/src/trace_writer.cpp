#include "auraplug/hybrid_bt/trace_writer.hpp"

#include <cstdio>

namespace aura::hybrid_bt {

namespace {

constexpr std::string_view kPass = " \xE2\x9C\x93 ";  // " ✓ "
constexpr std::string_view kFail = " \xE2\x9C\x97 ";  // " ✗ "

// Appends every part to `out` (no temporaries).
template <class... Parts>
void put(std::string& out, const Parts&... parts) {
  (out.append(std::string_view(parts)), ...);
}

std::string_view or_unknown(std::string_view value) { return value.empty() ? std::string_view("unknown") : value; }

// Separates the parts of a passing check's facts; `start` is where they begin in `out`.
void separate(std::string& out, std::size_t start) {
  if (out.size() > start) out += "; ";
}

void append_passed(std::string& out, const GateResult& gates) {
  const task::Skill& skill = *gates.leaf->skill;
  out += kPass;
  const std::size_t start = out.size();
  if (!skill.trigger_after_steps.empty()) {
    out += "trigger ";
    for (std::size_t i = 0; i < skill.trigger_after_steps.size(); ++i) {
      if (i) out += ", ";
      out += skill.trigger_after_steps[i];
    }
    out += " done";
  }
  if (gates.robot_checked) {
    separate(out, start);
    out += "robot idle";
  }
  if (const auto& instances = gates.leaf->instances; !instances.empty()) {
    separate(out, start);
    put(out, std::to_string(gates.instances_meeting), " of ", std::to_string(instances.size()),
        " argument sets meet the preconditions");
  }
  if (!skill.preconditions.always_true()) {
    separate(out, start);
    append_facts(out, gates.preconditions.facts);
  }
  if (gates.affordance_checked) {
    separate(out, start);
    out += gates.affordance_verdict ? "affordance feasible" : "no affordance verdict yet";
  }
}

void append_timer(std::string& out, const TimerCheck& timer) {
  switch (timer.state) {
    case TimerCheck::State::due: out += "timer due (t "; break;
    case TimerCheck::State::next_at: out += "timer next at "; break;
    case TimerCheck::State::fired_once: out += "timer fired at "; break;
    case TimerCheck::State::due_at: out += "timer due at "; break;
  }
  if (timer.state == TimerCheck::State::due) {
    append_number(out, timer.t);
    out += ")";
    return;
  }
  append_number(out, timer.at);
  out += " s";
  if (timer.state == TimerCheck::State::fired_once) return;
  out += " (t ";
  append_number(out, timer.t);
  out += ")";
}

// What fired a reactive leaf: "gesture stop", "utterance \"...\"", "timer due (t 3.00)".
void append_trigger(std::string& out, const ReactiveCheck& check) {
  const auto& rule = *check.leaf->rule;
  switch (rule.on) {
    case task::ReactiveRule::Trigger::timer: append_timer(out, check.timer); break;
    case task::ReactiveRule::Trigger::utterance: put(out, "utterance \"", check.utterance, "\""); break;
    case task::ReactiveRule::Trigger::gesture: put(out, "gesture ", rule.match); break;
    case task::ReactiveRule::Trigger::event: put(out, "event ", rule.match); break;
  }
}

void append_goal_note(std::string& out, const GoalCheck& goal) {
  using State = GoalCheck::State;
  switch (goal.state) {
    case State::no_goal:
    case State::pending: return;
    case State::holds: out += ", goal holds"; return;
    case State::waits_for_step: put(out, ", goal pending, waits for ", goal.step, " (", or_unknown(goal.step_status), ")"); return;
    case State::robot_busy: put(out, ", goal pending, robot.status == ", or_unknown(goal.robot)); return;
    case State::run_just_ended:
      out += ", goal pending, a run ended at ";
      append_number(out, goal.ended);
      out += " s, the model is asked on the next snapshot";
      return;
    case State::asked_recently:
      out += ", goal pending, model asked at ";
      append_number(out, goal.asked);
      out += " s, next at ";
      append_number(out, goal.next);
      out += " s";
      return;
    case State::no_candidate: out += ", goal pending, no skill that serves it passes the gates"; return;
  }
}

void append_confidence_note(std::string& out, const CompiledTree& tree, const ConfidenceCheck& confidence) {
  using State = ConfidenceCheck::State;
  switch (confidence.state) {
    case State::off:
    case State::not_numeric:
    case State::low: return;
    case State::not_reported: put(out, ", no ", tree.intent_confidence_field, " reported by ", tree.config.intent_source); return;
    case State::unknown: put(out, ", ", tree.intent_confidence_field, " unknown"); return;
    case State::high:
      put(out, ", ", tree.intent_confidence_field, " == ");
      append_number(out, confidence.confidence);
      out += " >= ";
      append_number(out, confidence.threshold);
      return;
  }
}

// After a skill's gates: the run it interrupts, or why the running one is not interrupted.
void append_interruption(std::string& out, const Interruption& interruption, const GateResult& gates) {
  if (!interruption.running) return;
  if (interruption.allowed) {
    if (gates.passed())
      put(out, "; interrupts ", interruption.running->id, " (interruptible, started by ", or_unknown(interruption.started_by), ")");
    return;
  }
  if (gates.failed == Gate::robot) put(out, " (running ", interruption.running->id, ": ", interruption.why_not, ")");
}

}  // namespace

void append_number(std::string& out, double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.2f", value);
  out += buffer;
}

void append_skill_ids(std::string& out, const CompiledTree& tree, const std::vector<std::size_t>& indices) {
  for (std::size_t i = 0; i < indices.size(); ++i) {
    if (i) out += ", ";
    out += tree.skills[indices[i]].skill->id;
  }
}

void append_gates(std::string& out, const CompiledTree& tree, const GateResult& gates) {
  if (gates.passed()) return append_passed(out, gates);
  out += kFail;
  const task::GatePolicy policy{tree.config.max_attempts, tree.config.held_objects_block,
                                tree.active_work ? &*tree.active_work : nullptr, &tree.human_agents};
  task::append_gate_failure(out, gates, policy);
}

std::string& TraceWriter::line(std::string_view label) {
  std::string& out = trace_.emplace_back();
  out.reserve(160);
  out.append(label);
  return out;
}

void TraceWriter::no_rules(std::string_view branch) { put(trace_.emplace_back(), branch, ": no rules"); }

void TraceWriter::safety(const SafetyLeaf& leaf, const task::Evaluation& evaluation) {
  std::string& out = line(leaf.label);
  out += evaluation.holds ? kPass : kFail;
  append_facts(out, evaluation.facts);
  if (!evaluation.holds) {
    if (evaluation.unknown) out += " (undetermined)";
    return;
  }
  put(out, " → ", to_string(leaf.decision));
}

void TraceWriter::reactive(const ReactiveCheck& check) {
  const ReactiveLeaf& leaf = *check.leaf;
  std::string& out = line(leaf.label);
  const bool timer = leaf.rule->on == task::ReactiveRule::Trigger::timer;
  if (timer ? check.timer.state != TimerCheck::State::due : !check.event) {
    out += kFail;
    if (timer) append_timer(out, check.timer);
    else out += leaf.absent;
    return;
  }
  out += check.fired ? kPass : kFail;
  append_trigger(out, check);
  if (check.condition_checked) {
    out += check.condition.holds ? "; " : " but condition false: ";
    append_facts(out, check.condition.facts);
    if (!check.condition.holds) return;
  }
  if (check.gates_checked) {
    put(out, "; ", tree_.skills[leaf.skill].skill->id);
    append_gates(out, tree_, check.gates);
    append_interruption(out, check.interruption, check.gates);
  }
  if (check.fired) put(out, " → ", to_string(leaf.decision));
}

void TraceWriter::phrase(const PhraseCheck& check) {
  std::string& out = line(kActionMappingLabel);
  if (!check.phrase) {
    put(out, kFail, "no unhandled utterance naming an action_mapping phrase");
    return;
  }
  out += check.fired() ? kPass : kFail;
  put(out, "utterance \"", check.utterance, "\" names ", check.phrase->key, "; ", tree_.skills[check.phrase->skill].skill->id);
  append_gates(out, tree_, check.gates);
  append_interruption(out, check.interruption, check.gates);
  if (check.fired()) put(out, " → ", to_string(DecisionType::execute_action));
}

void TraceWriter::dispatch_empty() { trace_.emplace_back("dispatch: no skills with trigger steps"); }

void TraceWriter::dispatch_robot(std::string_view robot) { put(line("dispatch"), kFail, "robot.status == ", or_unknown(robot)); }

void TraceWriter::skill(const SkillLeaf& leaf, const GateResult& gates) { append_gates(line(leaf.label), tree_, gates); }

void TraceWriter::conflict(const std::vector<std::size_t>& eligible) {
  std::string& out = line("dispatch");
  put(out, kFail, "conflict: ");
  append_skill_ids(out, tree_, eligible);
  out += " eligible";
}

void TraceWriter::no_fallback(std::string_view label, const ConfidenceCheck& confidence, const GoalCheck* goal) {
  std::string& out = line(label);
  put(out, kFail, "no conflict, no unhandled gesture or utterance");
  append_confidence_note(out, tree_, confidence);
  if (goal) append_goal_note(out, *goal);
}

void TraceWriter::ask_human(std::string_view label, const ModelSituation& situation) {
  put(line(label), kPass, to_string(situation.reason), ": ", situation.detail, " → ", to_string(DecisionType::ask_human));
}

void TraceWriter::dialogue_answer(std::string_view question, std::string_view heard, std::string_view skill) {
  put(line("dialogue:answer"), kPass, "\"", heard, "\" answers \"", question, "\" → ",
      to_string(DecisionType::execute_action), " ", skill);
}

void TraceWriter::append_model_head(std::string& out, const ModelSituation& situation) const {
  put(out, to_string(situation.reason), " (", situation.detail, "), candidates [");
  append_skill_ids(out, tree_, situation.candidates);
  out += "]: ";
}

void TraceWriter::model_refused(std::string_view label, const ModelSituation& situation, std::string_view reason) {
  std::string& out = line(label);
  out += kFail;
  append_model_head(out, situation);
  put(out, "refused: ", reason, " → ", to_string(DecisionType::wait));
}

void TraceWriter::model_executed(std::string_view label, const ModelSituation& situation, const ModelAnswer& answer,
                                 std::string_view call, const GateResult& gates) {
  std::string& out = line(label);
  out += kPass;
  append_model_head(out, situation);
  put(out, "model → ", to_string(DecisionType::execute_action), " ", call, " (");
  append_number(out, answer.confidence);
  put(out, "): ", answer.reason, "; ", call);
  append_gates(out, tree_, gates);
}

void TraceWriter::model_answered(std::string_view label, const ModelSituation& situation, const ModelAnswer& answer) {
  std::string& out = line(label);
  out += kPass;
  append_model_head(out, situation);
  put(out, "model → ", to_string(answer.type), " (");
  append_number(out, answer.confidence);
  put(out, "): ", answer.reason);
}

void TraceWriter::idle(const IdleCheck& check) {
  if (!check.done()) {
    put(line("idle:wait"), kPass, "nothing to do");
    return;
  }
  std::string& out = line(check.running ? "idle:wait" : "idle:complete");
  out += kPass;
  if (check.complete_flag) out += "complete == true";
  else put(out, "steps.", check.done_step, " == completed");
  if (check.running) put(out, "; ", check.running->id, " still running");
  else put(out, " → ", to_string(DecisionType::complete_task));
}

}  // namespace aura::hybrid_bt
