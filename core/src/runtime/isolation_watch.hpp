// isolation_watch.hpp (private to aura_runtime) -- what the runtime learns of its isolated
// skill executors and decision engine (workflow_config "isolation": "process";
// aura/plugin/isolation.hpp). Monitors are watched by their MonitorRunner.
// Each cycle, take_faults() returns the faults that happened since the last cycle, oldest
// first: the runtime stops and latches the robot for an executor's (its process, which
// held the arm, is gone: the twin with it, a UR controller by its heartbeat watchdog) and
// logs an engine's (its decisions are WAIT until the restart). summary() is summary.json's
// "isolation": per isolated instance its kind, restarts, faults and whether it is down.
// THREAD: the cycle thread.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "aura/plugin/instance.hpp"

namespace aura::runtime {

struct IsolationFault {
  std::string instance;
  task::Kind kind = task::Kind::skill_executor;
  std::string reason;  // the proxy's: the signal, the deadline, the memory limit
};

class IsolationWatch {
 public:
  IsolationWatch(const std::vector<plugin::SkillExecutorInstance*>& executors, plugin::DecisionEngineInstance* engine);

  bool empty() const { return watched_.empty(); }
  std::vector<IsolationFault> take_faults();
  nlohmann::json summary() const;

 private:
  struct Watched {
    const plugin::Instance* instance;
    task::Kind kind;
    std::size_t faults_seen = 0;
  };
  std::vector<Watched> watched_;  // only the isolated ones
};

}  // namespace aura::runtime
