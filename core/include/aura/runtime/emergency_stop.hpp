// aura/runtime/emergency_stop.hpp -- the stop that never waits for the cycle.
//
// The dispatcher arms it with the running skill's executor and run id when a run starts,
// and disarms it when the run ends. trigger() cancels that run on its executor at once,
// from any thread (the REST server, --stdin, the cycle watchdog, the signal watcher),
// without going through the cycle: an executor's cancel stops its backend (the prog
// executor's interpreter stop() halts the arm within one control period). The cycle sees
// the run cancelled at its next poll and records it; take_sent() tells it why.
// A trigger while nothing runs is recorded too (nothing to cancel).
// Calls into the executor are serialized by its instance (plugin.h); a hung monitor or a
// stuck cycle does not hold them. An in-process executor that itself hangs in a call
// cannot be stopped from here: that is what the controller-side heartbeat is for
// (docs/robot.md). A process-isolated one that is still inside another call after 250 ms
// is killed (its process held the arm, so the arm stops), and the cancel then returns.
// THREAD: every member is safe from any thread.
#pragma once

#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

namespace aura::plugin {
class SkillExecutorInstance;
}

namespace aura::runtime {

struct StopSent {
  std::string origin;  // "operator", "watchdog", "signal", "safety"
  std::string reason;
  std::string skill;   // empty when the robot was idle
  std::uint64_t run = 0;
  std::int64_t sent_ns = 0;  // steady clock, when the executor's cancel returned
  std::string error;         // the executor refused or failed (the stop may not have happened)
};

class EmergencyStop {
 public:
  void arm(plugin::SkillExecutorInstance* executor, std::uint64_t run, std::string skill);
  void disarm();

  // Cancels the armed run now; returns what was done (also kept for take_sent()).
  StopSent trigger(std::string origin, std::string reason);

  // The stops sent since the last call, oldest first.
  std::vector<StopSent> take_sent();

 private:
  std::mutex mutex_;  // held across the executor's cancel: one stop at a time
  plugin::SkillExecutorInstance* executor_ = nullptr;
  std::uint64_t run_ = 0;
  std::string skill_;
  std::vector<StopSent> sent_;
};

std::int64_t steady_ns();  // steady clock now, ns

}  // namespace aura::runtime
