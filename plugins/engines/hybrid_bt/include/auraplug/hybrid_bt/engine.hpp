// auraplug/hybrid_bt/engine.hpp -- ticking the compiled tree on a world snapshot.
//
// Engine::decide() walks the priority selector of tree.hpp over one snapshot and returns a
// Decision with its trace. The principles of paper §3.5.3 are enforced by the gates every
// skill passes before it can run, whoever chose it (dispatch leaf, reactive rule or model):
//   - safety first: the safety leaves are ticked before anything else, in every mode;
//   - human priority: a skill that touches an object a human holds (its location is a
//     human agent, or its held_by attribute names one), or any skill while the config's
//     active_work condition holds, is held back -- unless a gesture or utterance asked;
//   - DAG dependencies: every trigger_after_steps step is completed;
//   - no repetition: a skill that is running, succeeded, or has used max_attempts runs
//     (extensions.skills in the snapshot) never starts again;
//   - the robot is idle and the skill's preconditions hold.
//   - affordance (config "affordance.gate"): the affordance monitor does not mark it infeasible.
// A model answer that is malformed, outside the catalog or the candidates, or fails a
// gate becomes WAIT with the reason in the trace; it never reaches the robot. An answer
// running a template skill carries its arguments ("parameters"): every parameter_kinds
// entry given, each naming a scene object / region of its kind, no unknown key, and the
// preconditions with the arguments put in holding now; the decision's target is them.
//
// Goal-driven fallback (hybrid): when the profile's goal does not hold, the robot is idle
// and no safety, reactive or dispatch leaf decides, the model is asked -- again at once
// after a skill run ended, otherwise at most every goal_retry_s. No call once it holds.
//
// Planner (planner.hpp, config "planner"): in bt-only it makes the goal's moves; in hybrid
// it makes them when the model call fails (until the next call) or instead of the model
// ("use": "first"), and refuses a model move after which the goal cannot be reached.
//
// Timers keep the time each timer rule last fired. In hybrid and llm-only modes the engine
// keeps them itself (reset() clears them). In bt-only mode the engine is a pure function of
// the snapshot: it reads them from the snapshot's last_decision.timers, which is the
// "timers" member of the decision it returned before (the runtime records every decision).
// THREAD: one Engine is used by one thread at a time (the host serializes calls).
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "auraplug/hybrid_bt/decision.hpp"
#include "auraplug/hybrid_bt/planner.hpp"
#include "auraplug/hybrid_bt/tree.hpp"

namespace aura::hybrid_bt {

// Sends an OpenAI-style chat request body to the model service and returns the response
// body. Throws (any std::exception) when the service fails or is absent.
using ModelChat = std::function<std::string(const std::string& request_json)>;

class Engine {
 public:
  explicit Engine(CompiledTree tree, ModelChat chat = {});

  Decision decide(const nlohmann::json& snapshot);
  void reset();

  const CompiledTree& tree() const { return tree_; }
  std::uint64_t model_calls() const { return model_calls_; }

 private:
  CompiledTree tree_;
  Planner planner_;  // over tree_ (planner.hpp)
  ModelChat chat_;
  std::map<std::string, double> timers_;
  std::uint64_t model_calls_ = 0;
  std::optional<double> goal_asked_t_;  // t of the last goal-driven model call
  bool goal_model_failed_ = false;      // it failed: the planner decides (config planner.use)
};

}  // namespace aura::hybrid_bt
