// auraplug/performance/tracker.hpp -- skill execution monitoring (paper §3.3.6), without the
// plugin. Fed one world snapshot per cycle (docs/world-model.md), it classifies failures:
//   not_started          the engine decided EXECUTE_ACTION <skill> but no run of it began
//                        within start_timeout_s, or the runtime reported skill_rejected;
//   stalled              a run is still running after estimated_duration_s * stall_factor
//                        + stall_margin_s (robot_skills.json's estimate);
//   effect_not_observed  after a run succeeded, the observer (an evidence source, default
//                        "perception") did not report every observable effect (an effect on
//                        a scene object's attribute) within effect_timeout_s;
//   dropped_object       ... or it reported the object somewhere that is neither the
//                        effect's value nor where the object was when the run started.
// The world's own object fields cannot tell: the runtime applies a skill's effects on
// success, so only the observer's latest evidence (snapshot monitors.<observer>.result,
// newer than the run's end) counts as an observation.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "aura/task/task.hpp"

namespace aura::performance {

struct Config {
  std::string observer = "perception";
  double stall_factor = 1.5;
  double stall_margin_s = 2.0;
  double start_timeout_s = 2.0;
  double effect_timeout_s = 5.0;
  std::vector<std::string> robot_error_on;  // classes that also set robot.status = error
};

inline constexpr const char* kConfigSchema = R"({
  "type": "object",
  "additionalProperties": false,
  "properties": {
    "observer": {"type": "string", "minLength": 1},
    "stall_factor": {"type": "number", "minimum": 1},
    "stall_margin_s": {"type": "number", "minimum": 0},
    "start_timeout_s": {"type": "number", "exclusiveMinimum": 0},
    "effect_timeout_s": {"type": "number", "exclusiveMinimum": 0},
    "robot_error_on": {"type": "array", "uniqueItems": true,
                       "items": {"enum": ["not_started", "stalled", "effect_not_observed", "dropped_object"]}}
  }
})";

Config parse_config(const nlohmann::json& config);

struct Failure {
  std::string skill;
  std::string failure_class;
  std::string detail;
};

class Tracker {
 public:
  Tracker(const task::Task& task, Config config);

  // One snapshot; the evidence patch when something was classified or a state changed:
  //   events      [{"type": "skill_failure", "class": C, "skill": id, "detail": "..."}]
  //   extensions  {"performance": {"skills": {id: {"state": "running|checking|ok|failed",
  //                                                "class": C, "detail": "..."}}}}
  //   robot       {"status": "error"} when C is in robot_error_on
  std::optional<nlohmann::json> observe(const nlohmann::json& snapshot);

  const std::vector<Failure>& failures() const { return failures_; }

 private:
  struct Effect {
    std::string object, attribute;
    std::string value;  // as text
    std::string before;  // the object's attribute when the run started
  };
  struct Run {
    std::string skill;
    std::int64_t number = 0;
    double start = 0.0, end = 0.0;
    std::string state;  // running | checking | ok | failed
    bool stall_reported = false;
    std::vector<Effect> pending;
  };

  void fail(Run& run, const std::string& failure_class, const std::string& detail, nlohmann::json& patch);
  void check_effects(Run& run, const nlohmann::json& snapshot, double t, nlohmann::json& patch);

  const task::Task& task_;
  Config config_;
  std::map<std::string, Run> runs_;  // latest run per skill
  std::map<std::string, std::int64_t> runs_seen_;
  std::optional<std::pair<std::string, double>> awaiting_start_;  // skill, decided at t
  std::int64_t runs_at_decision_ = 0;
  std::int64_t decisions_seen_ = 0;
  std::vector<Failure> failures_;
};

}  // namespace aura::performance
