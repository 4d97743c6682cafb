#include "decision_pipeline.hpp"

#include <cstdio>

#include <spdlog/spdlog.h>

#include "aura/runtime/emergency_stop.hpp"
#include "aura/world/task_adapter.hpp"

namespace aura::runtime {

namespace {

using decision::Decision;
using decision::DecisionType;

constexpr std::size_t kRecentDecisions = 200;

std::string one_line_trace(const nlohmann::json& trace) {
  std::string out;
  for (const auto& step : trace) {
    if (!out.empty()) out += " | ";
    out += step.is_string() ? step.get<std::string>() : step.dump();
  }
  return out;
}

// Reads an engine answer; a malformed one becomes WAIT with the problem in its trace.
Decision parse_answer(const std::string& text) {
  std::string problem;
  try {
    return decision::parse_decision(nlohmann::json::parse(text));
  } catch (const decision::DecisionError& e) {
    problem = std::string("the decision is malformed: ") + e.what();
  } catch (const nlohmann::json::exception& e) {
    problem = std::string("the decision is not JSON: ") + e.what();
  }
  spdlog::error("decision engine: {}; treated as WAIT", problem);
  Decision wait;
  wait.confidence = 0.0;
  wait.trace = nlohmann::json::array({"runtime: " + problem});
  return wait;
}

}  // namespace

void DecisionPipeline::decide(double t, const char* trigger) {
  if (!engine_) return;
  Decision d;
  try {
    d = parse_answer(engine_->decide(services_.read_world()));
  } catch (const std::exception& e) {
    d = Decision{};
    d.confidence = 0.0;
    d.trace = nlohmann::json::array({std::string("runtime: the engine failed: ") + e.what()});
    spdlog::error("decision engine failed: {}; treated as WAIT", e.what());
  }
  d.extra["cause"] = decision_cause(trigger);
  last_decide_t_ = t;
  record(d, decision::to_row(d, t, world_.cycle()));
  world_.mark_decided();
  act(d, t);
  world_.publish();
}

// Why the engine runs now, and the evidence behind it: among the fields the digest reads,
// the change received first of those applied in this cycle (deterministic: no wall time).
nlohmann::json DecisionPipeline::decision_cause(const char* trigger) const {
  nlohmann::json cause = {{"trigger", trigger}};
  const world::Provenance* first = nullptr;
  world::FieldId first_id = 0;
  for (world::FieldId id : world_.digest_fields()) {
    const world::Provenance& p = world_.provenance(id);
    if (p.source.empty() || p.applied_cycle != world_.cycle()) continue;
    if (!first || p.received_ns < first->received_ns) {
      first = &p;
      first_id = id;
    }
  }
  if (first) cause.update(cause_json({world_.fields()[first_id].path, *first}));
  return cause;
}

void DecisionPipeline::record(const Decision& d, const nlohmann::json& row) {
  ++ticks_;
  ++by_type_[static_cast<std::size_t>(d.type)];
  world_.record_decision(row);
  outputs_.decision(row);
  print(d, row.value("t", 0.0));
  recent_.push_back(row);
  if (recent_.size() > kRecentDecisions) recent_.pop_front();
}

nlohmann::json DecisionPipeline::by_type() const {
  nlohmann::json out = nlohmann::json::object();
  for (const DecisionType type : decision::kDecisionTypes)
    if (const auto n = by_type_[static_cast<std::size_t>(type)]; n > 0) out[to_string(type)] = n;
  return out;
}

void DecisionPipeline::print(const Decision& d, double t) {
  if (!options_.console.decision) return;
  const char* type = to_string(d.type);
  std::string key = type;
  key.append(":").append(d.skill());
  if (key == last_printed_) return;
  last_printed_ = std::move(key);
  options_.console.decision(t, type, d.skill(), one_line_trace(d.trace));
}

void DecisionPipeline::act(const Decision& d, double t) {
  switch (d.type) {
    case DecisionType::execute_action: start_skill(d, t); break;
    case DecisionType::abort:
      if (auto cancelled = dispatcher_.cancel(t, "aborted: " + d.reason.value_or("safety")))
        ledger_.finished(*cancelled, t);
      break;
    case DecisionType::complete_task: world_.set_complete(); break;
    case DecisionType::speak:
    case DecisionType::ask_human:
      apply_runtime_patch(world_, outputs_,
                          {{"events", nlohmann::json::array({{{"type", d.type == DecisionType::speak ? "robot_speech"
                                                                                                    : "robot_question"},
                                                              {"text", d.text()}}})}},
                          t);
      break;
    case DecisionType::wait: break;
  }
  if (after_act_) after_act_(d, t);
}

void DecisionPipeline::start_skill(const Decision& d, double t) {
  const std::string& skill = d.skill();
  const bool busy = dispatcher_.busy();
  if (busy && !may_interrupt(d)) {
    spdlog::warn("decision EXECUTE_ACTION {} ignored: the robot is running '{}'", skill, dispatcher_.current()->skill);
    return;
  }
  if (const task::SafetyRule* rule = guard_.holding()) {
    // Whatever the engine says, no motion starts while a safety rule holds.
    const std::string why = "refused by safety rule " + rule->id + ": " + rule->message;
    spdlog::warn("decision EXECUTE_ACTION {} {}", skill, why);
    ledger_.rejected(skill, why, t);
    return;
  }
  if (monitor_hold_) {
    // The stop sent when the monitor degraded holds until it recovers.
    const std::string why = "refused: " + *monitor_hold_ + "; no motion starts until it recovers";
    if (last_hold_refusal_ != skill + why) spdlog::warn("decision EXECUTE_ACTION {} {}", skill, why);
    last_hold_refusal_ = skill + why;  // the engine asks again every cycle: logged once
    ledger_.rejected(skill, why, t);
    return;
  }
  if (busy) interrupt(d, t);
  try {
    const nlohmann::json parameters = d.parameters.value_or(nlohmann::json::object());
    dispatcher_.start(skill, parameters, t);
    ledger_.started(skill, parameters, t, decision_origin(d));
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    ledger_.rejected(skill, e.what(), t);
  }
}

// Every safety rule after every commit (DESIGN §3). An ABORT rule that has just begun to
// hold, or holds while the robot runs, stops the robot in this cycle: the ABORT is
// recorded (origin "safety_guard"), the run cancelled (the executor stops its backend)
// and the engine is not asked this cycle. Other rules' decisions (WAIT, ASK_HUMAN, SPEAK)
// are the engine's: the digest covers their fields, so it runs in this cycle too.
bool DecisionPipeline::enforce_safety(double t) {
  if (guard_.empty()) return false;
  for (const SafetyHit& hit : guard_.check(world_)) {
    if (hit.rule->decision != decision::to_string(DecisionType::abort) || (!hit.rising && !dispatcher_.busy())) continue;
    const std::string skill = dispatcher_.busy() ? dispatcher_.current()->skill : std::string();
    std::optional<SkillRun> cancelled = dispatcher_.cancel(t, "aborted: safety rule " + hit.rule->id);
    const std::int64_t sent_ns = steady_ns();
    Decision abort;
    abort.type = DecisionType::abort;
    abort.reason = hit.rule->message;
    abort.trace = nlohmann::json::array(
        {describe_hit(hit), skill.empty() ? "robot idle: nothing to cancel" : "run '" + skill + "' cancelled, robot stop sent"});
    abort.extra = {{"origin", "safety_guard"}, {"rule", hit.rule->id}, {"cause", {{"trigger", "safety"}}}};
    if (hit.cause) abort.extra["cause"].update(cause_json(*hit.cause));
    record(abort, decision::to_row(abort, t, world_.cycle()));
    if (cancelled) ledger_.finished(*cancelled, t);
    nlohmann::json stop = {{"origin", "safety"}, {"rule", hit.rule->id}, {"t", t}, {"cycle", world_.cycle()},
                           {"skill", skill.empty() ? nlohmann::json() : nlohmann::json(skill)}};
    if (hit.cause) {
      const double cycles = static_cast<double>(world_.cycle() - hit.cause->write.received_cycle);
      const double ms = static_cast<double>(sent_ns - hit.cause->write.received_ns) * 1e-6;
      stop["cause"] = cause_json(*hit.cause);
      stop["latency_cycles"] = cycles;  // the ms (wall time) are in timing.safety
      safety_.latency_cycles.push_back(cycles);
      safety_.latency_ms.push_back(ms);
    }
    safety_.stops.push_back(std::move(stop));
    last_decide_t_ = t;
    world_.publish();
    return true;
  }
  return false;
}

std::optional<std::string> DecisionPipeline::safety_violation() const {
  for (const auto& rule : task_.profile.safety_rules) {
    if (world::evaluate(rule.condition, world_).holds) return rule.id + ": " + rule.message;
  }
  return std::nullopt;
}

CommandResult DecisionPipeline::execute(const ExecuteSkill& c, double t) {
  const task::Skill* skill = task_.find_skill(c.skill);
  if (!skill) return {false, "unknown_skill", "no skill '" + c.skill + "' in this task"};
  // Never forced: a safety rule, a busy robot.
  if (auto violation = safety_violation()) return {false, "safety", "refused by safety rule " + *violation};
  if (monitor_hold_) return {false, "safety", "refused: " + *monitor_hold_ + "; no motion starts until it recovers"};
  if (dispatcher_.busy()) return {false, "robot_busy", "the robot is running '" + dispatcher_.current()->skill + "'"};
  static const nlohmann::json kNoSnapshot = nlohmann::json::object();
  const auto snapshot = world_.snapshot();
  const ManualVerdict verdict = manual_.check(*skill, c.parameters, snapshot ? snapshot->json() : kNoSnapshot);
  if (verdict.refusal && !(c.force && verdict.can_force())) {
    spdlog::info("manual trigger of '{}' refused: {}", c.skill, verdict.refusal->message);
    return *verdict.refusal;
  }
  Decision d;
  d.type = DecisionType::execute_action;
  d.action = c.skill;
  d.parameters = c.parameters;
  d.extra = {{"origin", "operator"}};
  if (c.force) {
    const std::string overridden = verdict.refusal ? verdict.refusal->message : std::string("nothing (the gates passed)");
    spdlog::warn("manual trigger of '{}' forced by the operator, reason \"{}\"; overriding: {}", c.skill, c.reason,
                 overridden);
    d.trace = nlohmann::json::array({"manual: operator request, forced: " + c.reason, "safety rules clear; robot idle",
                                     verdict.refusal ? "gates overridden: " + verdict.refusal->message : verdict.passed});
    d.extra["forced"] = true;
    d.extra["force_reason"] = c.reason;
    if (verdict.refusal) d.extra["overridden"] = verdict.refusal->message;
  } else {
    d.trace = nlohmann::json::array({"manual: operator request", "safety rules clear; robot idle", verdict.passed});
  }
  record(d, decision::to_row(d, t, world_.cycle()));
  act(d, t);
  if (!dispatcher_.busy())
    return {false, "rejected",
            dispatcher_.last_refusal().empty() ? "the skill did not start (see the log)" : dispatcher_.last_refusal()};
  std::string started = "started '";
  started.append(c.skill).append(c.force ? "' (forced)" : "'");
  return {true, "ok", std::move(started)};
}

}  // namespace aura::runtime
