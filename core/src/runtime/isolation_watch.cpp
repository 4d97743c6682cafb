#include "isolation_watch.hpp"

namespace aura::runtime {

IsolationWatch::IsolationWatch(const std::vector<plugin::SkillExecutorInstance*>& executors,
                               plugin::DecisionEngineInstance* engine) {
  for (const auto* e : executors)
    if (e->isolation()) watched_.push_back({e, task::Kind::skill_executor});
  if (engine && engine->isolation()) watched_.push_back({engine, task::Kind::decision_engine});
}

std::vector<IsolationFault> IsolationWatch::take_faults() {
  std::vector<IsolationFault> out;
  for (Watched& w : watched_) {
    const auto state = w.instance->isolation();
    for (std::size_t i = w.faults_seen; i < state->faults.size(); ++i)
      out.push_back({w.instance->name(), w.kind, state->faults[i]});
    w.faults_seen = state->faults.size();
  }
  return out;
}

nlohmann::json IsolationWatch::summary() const {
  nlohmann::json out = nlohmann::json::object();
  for (const Watched& w : watched_) {
    const auto s = w.instance->isolation();
    out[w.instance->name()] = {{"kind", task::to_string(w.kind)}, {"restarts", s->restarts},
                               {"max_restarts", s->max_restarts}, {"faults", s->faults},
                               {"down", s->down},         {"gave_up", s->gave_up}};
  }
  return out;
}

}  // namespace aura::runtime
