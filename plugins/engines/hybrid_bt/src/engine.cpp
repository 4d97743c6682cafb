#include "auraplug/hybrid_bt/engine.hpp"

#include <utility>

#include "auraplug/hybrid_bt/snapshot_view.hpp"
#include "tick.hpp"

namespace aura::hybrid_bt {

namespace {

// bt-only: the timers of the decision the engine returned before (the snapshot's last_decision).
std::map<std::string, double> timers_from(const SnapshotView& view) {
  std::map<std::string, double> out;
  const auto& last = view.last_decision();
  auto timers = last.find("timers");
  if (timers == last.end() || !timers->is_object()) return out;
  for (const auto& [id, t] : timers->items())
    if (t.is_number()) out[id] = t.get<double>();
  return out;
}

}  // namespace

Engine::Engine(CompiledTree tree, ModelChat chat) : tree_(std::move(tree)), planner_(tree_), chat_(std::move(chat)) {}

Decision Engine::decide(const nlohmann::json& snapshot) {
  const SnapshotView view(snapshot);
  Decision decision;
  decision.trace.reserve(4 + tree_.safety.size() + tree_.reactive.size() + tree_.dispatch.size());
  const bool pure = tree_.config.mode == Mode::bt_only;
  std::map<std::string, double> timers = pure ? timers_from(view) : timers_;
  Tick(tree_, planner_, view, chat_, TickMemory{timers, model_calls_, goal_asked_t_, goal_model_failed_}, decision).run();
  decision.timers = timers;
  if (!pure) timers_ = std::move(timers);
  return decision;
}

void Engine::reset() {
  timers_.clear();
  goal_asked_t_.reset();
  goal_model_failed_ = false;
}

}  // namespace aura::hybrid_bt
