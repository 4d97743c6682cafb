// aura/runtime/run_observer.hpp -- something that lives beside one run (the REST API).
//
// The composition root (aura/host/host_run.hpp) makes it from a factory once the Runtime
// exists and before the cycle starts, tells it when the cycle has ended, and destroys it
// before the Runtime.
#pragma once

#include <functional>
#include <memory>

namespace aura::task {
struct Task;
}

namespace aura::runtime {

class Runtime;
struct RunResult;

class RunObserver {
 public:
  virtual ~RunObserver() = default;
  // On the cycle's thread, after run() returned and before the report is printed.
  virtual void run_ended(const RunResult& result) = 0;
  // After the report was printed, before the Runtime goes; may block (e.g. keep serving
  // an ended run until SIGINT/SIGTERM).
  virtual void before_exit() {}
};
// Throws std::runtime_error when the observer cannot start (the run then does not start).
using RunObserverFactory = std::function<std::unique_ptr<RunObserver>(Runtime&, const task::Task&)>;

}  // namespace aura::runtime
