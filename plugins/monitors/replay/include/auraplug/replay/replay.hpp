// auraplug/replay/replay.hpp -- the replay monitor's logic (the "skip intent monitor" condition
// of paper Table 5): it replays known step states and state variables as if an intent
// monitor had produced them, with a configurable delay and seeded noise.
//
// Inputs: an episode's annotations (every step start and end and every state keyframe is
// a change point; the belief at a change point is the ground truth there, computed by
// aura::eval::intent_ground_truth, the scorer's own rule) or live "step_state" events
// ({"t", "type": "step_state", "steps": {...}, "state": {...}}).
//
// Each belief is released at source_t + delay_s + jitter (jitter uniform in
// [-jitter_s, +jitter_s], the sum clamped to >= 0); beliefs arrive in order (a release is
// never earlier than the previous one). take_due(now) returns the newest belief released
// by `now` (older ones due at the same time are superseded, as a later answer would be).
// Noise, decided by hashing (seed, belief index, what) so a seed always gives the same
// result: a belief is dropped with probability `drop`; each step's status is replaced by
// one of the two other statuses with probability `flip`.
//
// Owners: the evidence carries only the variables the replay writes (written_variables):
// a variable another monitor owns (a wrist IMU's operator_sudden_motion) is left to it,
// though the replay's belief (intent.jsonl) still holds the ground truth of every variable.
#pragma once

#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "aura/eval/track.hpp"
#include "auraplug/support/task_model.hpp"

namespace aura::replay {

struct Noise {
  std::uint64_t seed = 0;
  double drop = 0.0;
  double flip = 0.0;
  double jitter_s = 0.0;
};

struct ReplayConfig {
  enum class From { annotations, events };
  From from = From::annotations;
  std::string annotations = "source";  // "source": the run's source; else a file (relative: to the task dir)
  double delay_s = 0.0;
  Noise noise;
  std::string log = "intent.jsonl";  // under the run's output dir; "" = no log
  // The confidence its evidence claims ({"confidence": c}, and "confidence" in intent.jsonl);
  // unset: none (the world model's default). A noisy replay says < 1 (`--intent noisy`).
  std::optional<double> confidence;
  // Declared per-call latency (capabilities' latency_s) for `--offline latency`: with the
  // profile entry's `slow: true` each answer lands latency_s after its frame. Unset: none.
  std::optional<double> latency_s;
  // The state variables it writes; unset = every variable no other monitor owns.
  std::optional<std::vector<std::string>> variables = std::nullopt;
};

// The config as the host validated it against kConfigSchema; absent fields are defaults.
ReplayConfig parse_config(const nlohmann::json& config);

inline constexpr const char* kConfigSchema = R"schema({
  "type": "object",
  "additionalProperties": false,
  "properties": {
    "from": {"enum": ["annotations", "events"],
             "description": "annotations: the episode's annotations.json; events: step_state events from the source"},
    "annotations": {"type": "string", "minLength": 1,
                    "description": "\"source\" (the run's source's annotations.json) or a file, relative to the task folder"},
    "delay_s": {"type": "number", "minimum": 0, "maximum": 3600},
    "noise": {
      "type": "object",
      "additionalProperties": false,
      "properties": {
        "seed": {"type": "integer", "minimum": 0},
        "drop": {"type": "number", "minimum": 0, "maximum": 1},
        "flip": {"type": "number", "minimum": 0, "maximum": 1},
        "jitter_s": {"type": "number", "minimum": 0, "maximum": 3600}
      }
    },
    "log": {"type": "string", "description": "file name under the run's output dir (\"\" = none)"},
    "confidence": {"type": "number", "exclusiveMinimum": 0, "maximum": 1,
                   "description": "the confidence its evidence claims (default: none said)"},
    "latency_s": {"type": "number", "minimum": 0, "maximum": 3600,
                  "description": "declared per-call latency, for --offline latency with slow: true"},
    "variables": {"type": "array", "uniqueItems": true, "items": {"type": "string", "minLength": 1},
                  "description": "the state variables it writes (default: every variable no other monitor owns)"}
  }
})schema";

// What the replay believes at one moment: one intent.jsonl record and one evidence patch.
struct Belief {
  std::uint64_t index = 0;  // position in the input (noise is keyed on it)
  double source_t = 0.0;    // when it was true
  std::int64_t release_ns = 0;
  std::map<std::string, std::string> steps;
  std::string current_action = "idle";
  std::string next_action = "none";
  nlohmann::json state = nlohmann::json::object();
  std::vector<std::string> flipped;  // steps whose status the noise replaced

  nlohmann::json evidence() const;                 // {"steps": {...}, "state": {...}}
  nlohmann::json record(double t) const;           // the intent.jsonl line, answered at t
};

// The state variables a replay writes: config.variables, or by default every variable
// that has no owner or has a replay instance (a workflow_config monitor of plugin
// "replay") among its owners. Throws std::invalid_argument naming the entry for a listed
// variable the schema does not have or another monitor owns.
std::vector<std::string> written_variables(const ReplayConfig& config, const support::TaskModel& task);

// Problems of `annotations` against the task (steps not in the DAG, variables not in the
// schema, values of the wrong type), each "<file>: <pointer>: <reason>". Empty when fine.
std::vector<std::string> check_annotations(const eval::Annotations& annotations, const support::TaskModel& task,
                                           const std::string& file);

class Replayer {
 public:
  // Throws std::invalid_argument when config.variables names a variable it may not write.
  Replayer(ReplayConfig config, support::TaskModel task);

  // Schedules every change point of the annotations.
  void schedule_annotations(const eval::Annotations& annotations);

  // Schedules one step_state event. Throws std::invalid_argument (naming the field) for a
  // malformed event or unknown step, status or variable.
  void schedule_event(const nlohmann::json& event);

  // The newest belief released at or before `now_ns`, if any was released since the last
  // call (dropped beliefs never are).
  std::optional<Belief> take_due(std::int64_t now_ns);

  // The belief as evidence: Belief::evidence() with only the variables it writes.
  nlohmann::json evidence(const Belief& belief) const;
  const std::vector<std::string>& variables() const { return variables_; }

  std::size_t pending() const { return queue_.size(); }
  std::uint64_t dropped() const { return dropped_; }

 private:
  void schedule(Belief belief);

  ReplayConfig config_;
  support::TaskModel task_;
  std::vector<std::string> variables_;  // written_variables(config_, task_), sorted
  std::deque<Belief> queue_;  // release order
  std::uint64_t next_index_ = 0;
  std::int64_t last_release_ns_ = 0;
  std::uint64_t dropped_ = 0;
  std::map<std::string, std::string> event_steps_;         // merged step statuses of the events so far
  nlohmann::json event_state_ = nlohmann::json::object();  // merged state of the events so far
  std::map<std::string, double> in_progress_since_;        // events: when a step became in_progress
};

// Events are partial updates: steps and state merge key-wise into what earlier events said.
// Derived current / next action from step statuses (events without their own): current =
// the in-progress step that became so last (DAG order on ties) or "idle"; next = the first
// pending step (a step no event named counts as pending), in DAG order, whose dependencies
// are none of them pending, or "none".
std::string derive_current_action(const support::TaskModel& task, const std::map<std::string, std::string>& steps,
                                  const std::map<std::string, double>& in_progress_since);
std::string derive_next_action(const support::TaskModel& task, const std::map<std::string, std::string>& steps);

// A number in [0, 1) from (seed, index, salt): splitmix64, the same on every platform.
double noise_uniform(std::uint64_t seed, std::uint64_t index, std::uint64_t salt);

}  // namespace aura::replay
