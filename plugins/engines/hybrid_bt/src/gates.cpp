#include "auraplug/hybrid_bt/gates.hpp"

#include <algorithm>
#include <cctype>
#include <variant>

namespace aura::hybrid_bt {

namespace {

bool contains_words(std::string_view text, std::string_view keyword) {
  // Case-insensitive; the keyword must start and end on word boundaries.
  if (keyword.empty() || keyword.size() > text.size()) return false;
  auto is_word = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_'; };
  for (std::size_t at = 0; at + keyword.size() <= text.size(); ++at) {
    bool equal = true;
    for (std::size_t i = 0; i < keyword.size() && equal; ++i)
      equal = std::tolower(static_cast<unsigned char>(text[at + i])) == static_cast<unsigned char>(keyword[i]);
    if (!equal) continue;
    const bool starts = at == 0 || !is_word(text[at - 1]);
    const std::size_t end = at + keyword.size();
    const bool ends = end == text.size() || !is_word(text[end]);
    if (starts && ends) return true;
  }
  return false;
}

// The intent source's latest reported state, when it has one.
const nlohmann::json* reported_state(const SnapshotView& view, const std::string& source) {
  const auto& monitors = view.monitors();
  const auto report = monitors.find(source);
  if (report == monitors.end() || !report->is_object()) return nullptr;
  const auto result = report->find("result");
  if (result == report->end() || !result->is_object()) return nullptr;
  const auto state = result->find("state");
  return state != result->end() && state->is_object() ? &*state : nullptr;
}

}  // namespace

std::string_view event_string(const nlohmann::json& event, std::string_view key) {
  if (!event.is_object()) return {};
  auto it = event.find(key);
  if (it == event.end() || !it->is_string()) return {};
  return it->get_ref<const std::string&>();
}

task::GatePolicy Gates::policy() const {
  return {tree_.config.max_attempts, tree_.config.held_objects_block, tree_.active_work ? &*tree_.active_work : nullptr,
          &tree_.human_agents};
}

const nlohmann::json* affordance_reasons(const SnapshotView& view, const task::Skill& skill, bool* known) {
  if (known) *known = false;
  const auto& snapshot = view.json();
  const auto ext = snapshot.find("extensions");
  if (ext == snapshot.end() || !ext->is_object()) return nullptr;
  const auto verdict = ext->find("affordance");
  if (verdict == ext->end() || !verdict->is_object()) return nullptr;
  const std::string& id = skill.instance_of ? *skill.instance_of : skill.id;
  if (const auto feasible = verdict->find("feasible"); feasible != verdict->end() && feasible->is_array()) {
    for (const auto& name : *feasible) {
      if (name.is_string() && name.get_ref<const std::string&>() == id) {
        if (known) *known = true;
        return nullptr;
      }
    }
  }
  const auto infeasible = verdict->find("infeasible");
  if (infeasible == verdict->end() || !infeasible->is_object()) return nullptr;
  const auto reasons = infeasible->find(id);
  if (reasons == infeasible->end() || !reasons->is_array()) return nullptr;
  if (known) *known = true;
  return &*reasons;
}

GateResult Gates::skill(const SkillLeaf& leaf, bool check_robot, bool asked) {
  GateResult out;
  static_cast<task::SkillGates&>(out) = task::check_skill_gates(*leaf.skill, leaf.instances, leaf.touched_objects, policy(),
                                                                view_, check_robot, asked, active_work_);
  out.leaf = &leaf;
  if (!tree_.affordance_gate || !out.passed()) return out;
  out.affordance_checked = true;
  if (const nlohmann::json* reasons = affordance_reasons(view_, *leaf.skill, &out.affordance_verdict)) {
    out.failed = Gate::affordance;
    for (const auto& reason : *reasons)
      if (reason.is_string()) out.affordance.push_back(reason.get_ref<const std::string&>());
    if (out.affordance.empty()) out.affordance.push_back("no reason given");
  }
  return out;
}

std::vector<std::size_t> Gates::feasible(bool asked) {
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < tree_.skills.size(); ++i)
    if (skill(tree_.skills[i], /*check_robot=*/true, asked).passed()) out.push_back(i);
  return out;
}

TimerCheck Gates::timer(const task::ReactiveRule& rule, const std::map<std::string, double>& timers) const {
  TimerCheck out;
  out.t = view_.t();
  const auto fired = timers.find(rule.id);
  if (rule.every_s) {
    out.at = fired == timers.end() ? *rule.every_s : fired->second + *rule.every_s;
    if (!(out.t >= out.at)) out.state = TimerCheck::State::next_at;
    return out;
  }
  if (fired != timers.end()) {
    out.at = fired->second;
    out.state = TimerCheck::State::fired_once;
    return out;
  }
  out.at = rule.after_s.value_or(0.0);
  if (!(out.t >= out.at)) out.state = TimerCheck::State::due_at;
  return out;
}

std::optional<std::size_t> Gates::matching_event(const ReactiveLeaf& leaf) const {
  const auto& events = view_.events();
  const auto& rule = *leaf.rule;
  for (std::size_t i = 0; i < events.size(); ++i) {
    const auto& event = events[i];
    const std::string_view type = event_string(event, "type");
    switch (rule.on) {
      case task::ReactiveRule::Trigger::gesture:
        if (type == "gesture" && event_string(event, "gesture") == rule.match) return i;
        break;
      case task::ReactiveRule::Trigger::utterance:
        if (type == "utterance") {
          const std::string_view text = event_string(event, "text");
          for (const auto& keyword : leaf.keywords)
            if (contains_words(text, keyword)) return i;
        }
        break;
      case task::ReactiveRule::Trigger::event:
        if (type == rule.match || event_string(event, "name") == rule.match) return i;
        break;
      case task::ReactiveRule::Trigger::timer: break;
    }
  }
  return std::nullopt;
}

ReactiveCheck Gates::reactive(const ReactiveLeaf& leaf, const std::map<std::string, double>& timers) {
  using Trigger = task::ReactiveRule::Trigger;
  const auto& rule = *leaf.rule;
  ReactiveCheck out;
  out.leaf = &leaf;
  if (rule.on == Trigger::timer) {
    out.timer = timer(rule, timers);
    if (out.timer.state != TimerCheck::State::due) return out;
  } else {
    out.event = matching_event(leaf);
    if (!out.event) return out;
    if (rule.on == Trigger::utterance) out.utterance = event_string(view_.events()[*out.event], "text");
  }
  if (!rule.condition.always_true()) {
    out.condition_checked = true;
    out.condition = rule.condition.evaluate(view_);
    if (!out.condition.holds) return out;
  }
  if (leaf.decision == DecisionType::execute_action) {
    out.gates_checked = true;
    const bool asked = rule.on == Trigger::gesture || rule.on == Trigger::utterance;
    const auto rank = static_cast<std::size_t>(&leaf - tree_.reactive.data());
    out.interruption = check_interruption(tree_, view_, rank, *tree_.skills[leaf.skill].skill);
    out.gates = skill(tree_.skills[leaf.skill], /*check_robot=*/!out.interruption.allowed, asked);
    if (!out.gates.passed()) return out;
  }
  out.fired = true;
  return out;
}

PhraseCheck Gates::phrase(const std::vector<bool>& handled) {
  PhraseCheck out;
  const auto& events = view_.events();
  for (std::size_t i = 0; i < events.size() && !out.phrase; ++i) {
    if ((i < handled.size() && handled[i]) || event_string(events[i], "type") != "utterance") continue;
    const std::string_view text = event_string(events[i], "text");
    for (const auto& phrase : tree_.phrases) {
      if ((!out.phrase || phrase.words.size() > out.phrase->words.size()) && names_phrase(text, phrase.words)) {
        out.phrase = &phrase;
        out.event = i;
        out.utterance = text;
      }
    }
  }
  if (!out.phrase) return out;
  const SkillLeaf& leaf = tree_.skills[out.phrase->skill];
  out.interruption = check_interruption(tree_, view_, tree_.reactive.size(), *leaf.skill);
  out.gates = skill(leaf, /*check_robot=*/!out.interruption.allowed, /*asked=*/true);
  return out;
}

ConfidenceCheck Gates::confidence() const {
  ConfidenceCheck out;
  if (tree_.intent_confidence_field.empty() || !tree_.config.fallback_on_low_confidence) return out;
  // Only a confidence the intent source reported in its latest evidence counts: the
  // schema default is no estimate.
  const nlohmann::json* state = reported_state(view_, tree_.config.intent_source);
  if (!state || !state->contains(tree_.intent_confidence_field)) {
    out.state = ConfidenceCheck::State::not_reported;
    return out;
  }
  const auto value = view_.lookup(tree_.intent_confidence_field);
  if (!value) {
    out.state = ConfidenceCheck::State::unknown;
    return out;
  }
  if (const auto* d = std::get_if<double>(&*value)) out.confidence = *d;
  else if (const auto* i = std::get_if<std::int64_t>(&*value)) out.confidence = static_cast<double>(*i);
  else {
    out.state = ConfidenceCheck::State::not_numeric;
    return out;
  }
  out.threshold = tree_.confidence_threshold;
  out.state = out.confidence >= out.threshold ? ConfidenceCheck::State::high : ConfidenceCheck::State::low;
  return out;
}

// The goal-driven fallback (hybrid): the profile's goal does not hold, the robot is idle
// and a skill whose effects write a field the goal reads passes the gates. Asked again on
// the first snapshot after a skill run ended since the last goal-driven call, otherwise
// not before goal_retry_s has passed.
GoalCheck Gates::goal(std::optional<double> goal_asked_t) {
  using State = GoalCheck::State;
  GoalCheck out;
  const auto& goal = tree_.task->profile.goal;
  if (!goal) return out;
  out.achieved = goal->achieved.evaluate(view_);
  out.state = State::holds;
  if (out.achieved.holds) return out;
  for (const auto& step : tree_.config.goal_after_steps) {
    out.step_status = view_.step(step);
    if (out.step_status != "completed") {
      out.step = step;
      out.state = State::waits_for_step;
      return out;
    }
  }
  out.robot = view_.robot_status();
  if (out.robot != "idle") {
    out.state = State::robot_busy;
    return out;
  }
  // The model decides on the world a run left: not in the cycle the run ended in, whose
  // snapshot may not show its outcome yet (poses arrive as evidence), but on the next one.
  const auto ended = view_.last_skill_end();
  if (ended && *ended >= view_.t()) {
    out.ended = *ended;
    out.state = State::run_just_ended;
    return out;
  }
  if (goal_asked_t) {
    out.asked = *goal_asked_t;
    out.next = *goal_asked_t + tree_.config.goal_retry_s;
    if (!(ended && *ended >= *goal_asked_t) && view_.t() < out.next) {
      out.state = State::asked_recently;
      return out;
    }
  }
  for (std::size_t index : feasible(false))
    if (tree_.skills[index].serves_goal) out.candidates.push_back(index);
  out.state = out.candidates.empty() ? State::no_candidate : State::pending;
  return out;
}

IdleCheck Gates::idle() const {
  IdleCheck out;
  for (const auto& step : tree_.terminal_steps) {
    if (view_.step(step) == "completed") {
      out.done_step = step;
      break;
    }
  }
  out.complete_flag = out.done_step.empty() && view_.complete();
  if (!out.done()) return out;
  for (const auto& leaf : tree_.skills) {
    if (view_.skill_run(leaf.skill->id).status == "running") {
      out.running = leaf.skill;
      break;
    }
  }
  return out;
}

}  // namespace aura::hybrid_bt
