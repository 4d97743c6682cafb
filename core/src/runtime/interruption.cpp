// Interrupting the running skill for a higher-priority decision (docs/runtime.md,
// "Interrupting a skill"). The engine decides whether its decision outranks the run (the
// hybrid_bt engine: auraplug/hybrid_bt/interruption.hpp) and names the run in
// "interrupts"; the runtime holds the skill's own promise: a skill declared
// `interruptible: false` is never cancelled here (only safety and ABORT stop it).
#include <spdlog/spdlog.h>

#include "aura/task/skill_gates.hpp"
#include "decision_pipeline.hpp"

namespace aura::runtime {

std::string decision_origin(const decision::Decision& d) {
  for (const char* key : {"origin", "source"}) {
    const auto it = d.extra.find(key);
    if (it != d.extra.end() && it->is_string()) return it->get<std::string>();
  }
  return {};
}

bool DecisionPipeline::may_interrupt(const decision::Decision& d) const {
  const auto& running = dispatcher_.current();
  if (!running) return true;
  if (running->operator_motion) return false;  // the operator's run (a robot command, teleoperation) is theirs to end
  const auto named = d.extra.find("interrupts");
  if (named == d.extra.end() || !named->is_string() || named->get_ref<const std::string&>() != running->skill) return false;
  if (running->skill == d.skill()) return false;
  const task::Skill* skill = task_.find_skill(running->skill);
  if (skill && !task::interruptible(task_, *skill)) {
    spdlog::info("'{}' is not interruptible: it finishes before {}", running->skill, d.skill());
    return false;
  }
  return true;
}

void DecisionPipeline::interrupt(const decision::Decision& d, double t) {
  std::string by = decision_origin(d);
  if (by.empty()) by = "the engine";
  const std::string skill = dispatcher_.current() ? dispatcher_.current()->skill : std::string();
  if (auto cancelled = dispatcher_.cancel(t, "interrupted by " + by + " for " + d.skill())) {
    spdlog::info("skill '{}' interrupted by {}: {} starts", skill, by, d.skill());
    ledger_.interrupted(*cancelled, t, by);
  }
}

}  // namespace aura::runtime
