// dialogue.hpp (private to aura_runtime) -- the context an ASK_HUMAN question opens
// (docs/voice.md "Dialogue").
//
// The context is world-model state the runtime writes (source "runtime"), so the engine
// reads it and the trace can name it:
//   extensions.dialogue = {"open": true, "question": Q, "asked_t": t, "deadline_t": t + timeout_s}
// and, once it closes, {"open": false, "question", "asked_t", "outcome": "answered" |
// "timeout", "closed_t", "answer"?, "skill"?, "default"?}. The engine routes an answer
// heard while it is open (hybrid_bt: "dialogue:answer") and the runtime closes it when that
// decision is made. No answer by the deadline is a logged timeout; the configured default
// ("wait" or a skill id) is what to do then. THREAD: cycle thread only.
#pragma once

#include <optional>
#include <string>

#include "aura/decision/decision.hpp"
#include "aura/runtime/run_outputs.hpp"
#include "aura/task/workflow_config.hpp"
#include "aura/world/world_model.hpp"

namespace aura::runtime {

class Dialogue {
 public:
  Dialogue(const task::DialogueConfig& config, world::WorldModel& world, RunOutputs& outputs)
      : config_(config), world_(world), outputs_(outputs) {}

  // An ASK_HUMAN: opens the context; false when the same question is open already (the
  // engine asks again on every decision while its situation lasts: it is said once).
  bool ask(const std::string& question, double t);
  // A decision was made: an answer routed to the open question closes it.
  void decided(const decision::Decision& d, double t);
  // Past the deadline: the timeout is logged and written; returns the default skill to
  // request, if the config names one.
  std::optional<std::string> expire(double t);
  bool open() const { return open_; }

 private:
  void close(const char* outcome, double t, nlohmann::json extra);

  const task::DialogueConfig& config_;
  world::WorldModel& world_;
  RunOutputs& outputs_;
  bool open_ = false;
  std::string question_;
  double asked_t_ = 0.0;
};

}  // namespace aura::runtime
