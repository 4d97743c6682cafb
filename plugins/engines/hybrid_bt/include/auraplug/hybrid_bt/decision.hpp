// auraplug/hybrid_bt/decision.hpp -- what the engine answers on every tick (paper §3.5.2).
//
// A Decision is a value: its type, the skill it runs (EXECUTE_ACTION only), the target
// (the skill's parameters), a confidence in [0, 1], the text to say (SPEAK / ASK_HUMAN /
// ABORT), the leaf that produced it ("source") and the trace -- one line per branch or leaf
// visited, naming the facts it read, e.g.
//   auto:move_resin_to_workplace ✓ trigger place_cup_on_scale done; resin_added == false
// Its JSON form is the decision of plugin.h (see docs/decision-engine.md, "Decisions").
//
// This header is the engine's one decision vocabulary: the tree's leaves, the tick (which
// fills a Decision in one place, Tick::decide), the trace writer, the model answer and the
// plugin all use DecisionType and Decision from here. The type and its names are the core's
// (aura/decision/decision.hpp), so the host and the engine cannot disagree on them; the
// struct adds what only the engine knows (the deciding leaf, nodes visited, timers).
#pragma once

#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "aura/decision/decision.hpp"

namespace aura::hybrid_bt {

using decision::DecisionType;
using decision::decision_type_from_string;
using decision::to_string;  // "WAIT", "EXECUTE_ACTION", ...

struct Decision {
  DecisionType type = DecisionType::wait;
  std::string action;                       // skill id; empty = null
  nlohmann::json target;                    // the skill's parameters; null when none
  double confidence = 1.0;
  std::string message;                      // text to say or show; may be empty
  std::string source;                       // the deciding leaf: "safety:ppe", "auto:<skill>", ...
  std::vector<std::string> trace;           // branches and leaves visited, in order
  std::size_t nodes_visited = 0;            // tree nodes ticked for this decision
  std::map<std::string, double> timers;     // timer rule id -> time it last fired (s)
  std::string interrupts;                   // EXECUTE_ACTION: the running skill it interrupts; "" none

  // {"type", "action" (string|null), "target", "parameters" (EXECUTE_ACTION with a target:
  //  the same object, what the runtime passes to the executor), "confidence", "message",
  //  "source", "trace", "nodes_visited", "timers" (only when the task has timer rules),
//  "interrupts" (only when it interrupts a running skill: its id; interruption.hpp)}.
  nlohmann::json to_json(bool with_timers) const;
};

}  // namespace aura::hybrid_bt
