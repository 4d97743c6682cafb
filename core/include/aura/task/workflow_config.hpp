// aura/task/workflow_config.hpp -- which plugins a task activates (task_profile.json's
// "workflow_config") and with what config.
//
//   "workflow_config": {
//     "monitors": [
//       {"name": "intent", "plugin": "intent", "enabled": true, "priority": 50,
//        "slow": true, "every_n_frames": 30, "every_s": 2.0, "gate": "activity.active",
//        "fatal_when_degraded": false, "step_states": true, "writes": ["current_phase"], "config": {...}}
//     ],
//     "decision_engine": {"plugin": "hybrid_bt", "mode": "hybrid", "config": {...}},
//     "skill_executors": [{"name": "prog", "plugin": "prog", "config": {...}}],
//     "loop": {"rate_hz": 30, "max_cycles": 0},
//     "outputs": {"sync_every_s": 1.0, "evidence_max_mb": 512}
//   }
//
// "name" (the instance name, unique in the task) defaults to "plugin". "enabled" defaults
// to true; a disabled entry is kept (and listed) but never loaded.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "aura/json/diagnostic.hpp"

namespace aura::task {

enum class Kind { monitor, skill_executor, decision_engine };
const char* to_string(Kind kind);

// The default of a monitor's "max_evidence_hz".
inline constexpr double kDefaultMaxEvidenceHz = 1000.0;

// An entry's "isolation" (any kind; docs/configuration.md): "none" (the default, in the host's own
// process) or "process" (its own aura-plugin-runner process; aura/plugin/isolation.hpp),
// given as the string or as {"mode": "process", "deadline_s", "max_restarts",
// "restart_backoff_s", "memory_limit_mb"}.
struct Isolation {
  bool process = false;
  double deadline_s = 5.0;          // a call longer than this kills the runner
  int max_restarts = 3;             // restarts after faults; then degraded for good
  double restart_backoff_s = 0.5;   // before the first restart; doubles with each
  std::optional<double> memory_limit_mb;  // the runner's resident size; over it: killed
};

struct PluginUse {
  Kind kind = Kind::monitor;
  std::string name;    // instance name, unique within the task
  std::string plugin;  // plugin name: the file aura_<plugin>.so
  bool enabled = true;
  nlohmann::json config = nlohmann::json::object();
  std::string pointer;  // where in the profile this entry is ("/workflow_config/monitors/0")

  // Monitor scheduling, overriding what the plugin declares (see plugin.h capabilities).
  int priority = 0;  // evidence conflict rule: higher wins within a cycle
  std::optional<bool> slow;
  std::optional<int> every_n_frames;
  std::optional<double> every_s;
  std::optional<std::string> gate;
  bool fatal_when_degraded = false;
  // "safety_critical": the robot is stopped in the cycle the monitor becomes degraded
  // (the run goes on; fatal_when_degraded ends it).
  bool safety_critical = false;
  Isolation isolation;
  // The monitor writes the DAG's step states (steps.*): the decision engine's automatic
  // dispatch waits for them (aura-host --check and the run's start say when none does).
  bool step_states = false;
  // "writes": the fields the monitor says it writes (aura-host --check warns when two
  // monitors write one field that neither owns). Empty when not declared.
  std::vector<std::string> writes = {};
  // "max_evidence_hz": the most evidence patches a second (host time: media time offline)
  // the host takes from this monitor, with a burst of one second's worth; the rest is
  // refused with AURA_BUSY and counted in summary.json. 0 = no limit.
  double max_evidence_hz = kDefaultMaxEvidenceHz;

  // Decision engine: "hybrid" | "bt-only" | "llm-only" as the profile writes it; empty
  // when it names none (the engine's own default). It reaches the engine only through its
  // config (plugin::creation_config).
  std::string mode;
};

struct LoopConfig {
  double rate_hz = 30.0;
  long max_cycles = 0;  // 0 = unlimited
  // The cycle watchdog: the robot is stopped when no cycle has committed for this long.
  // Absent: 0.5 s on the live clock, off offline; 0 = off.
  std::optional<double> watchdog_s;
  // How long the cycle waits for an awaited monitor call that has no deadline_s of its own
  // before it leaves the monitor out (degraded). Absent: 2 s on the live clock, unbounded
  // offline (offline runs wait for every monitor by design).
  std::optional<double> monitor_deadline_s;
};

// What the run writes to --out (docs/configuration.md, "outputs").
struct OutputsConfig {
  // The JSONL files are fdatasync'ed and summary.json rewritten at most this often.
  double sync_every_s = 1.0;
  // evidence.jsonl stops growing at this size; later evidence still reaches the world
  // model but is not logged, and is counted per source in summary.json.
  double evidence_max_mb = 512.0;
};

// The robot's voice (docs/voice.md): how SPEAK and ASK_HUMAN are spoken. Absent: silent
// (the decisions stay robot_speech / robot_question events).
struct VoiceConfig {
  bool enabled = false;         // a "voice" section is given and not "enabled": false
  std::string voice = "en-us";  // espeak-ng voice name
  int rate_wpm = 160;
  std::string output = "alsa";  // "alsa" (play on `device`) | "wav" (files under --out/speech) | "none"
  std::string device = "default";
  std::optional<std::string> alsa_config;  // an ALSA configuration file (relative: the task dir)
};

// The context an ASK_HUMAN question opens (docs/voice.md "Dialogue").
struct DialogueConfig {
  double timeout_s = 20.0;             // no answer within it: a logged timeout
  std::string on_timeout = "wait";     // "wait" (nothing) or a skill id to request then
};

struct WorkflowConfig {
  std::vector<PluginUse> monitors;
  std::optional<PluginUse> decision_engine;
  std::vector<PluginUse> skill_executors;
  LoopConfig loop;
  OutputsConfig outputs;
  VoiceConfig voice;
  DialogueConfig dialogue;

  // Every use, monitors first, then executors, then the engine.
  std::vector<const PluginUse*> all() const;
};

// The JSON Schema of a "workflow_config" object (for embedding in the task profile's).
const nlohmann::json& workflow_config_schema();

// Parses a "workflow_config" object. `file` and `pointer` locate it for diagnostics;
// every problem found is appended to `out` (the result is partial when any was).
WorkflowConfig parse_workflow_config(const nlohmann::json& value, const std::string& file,
                                     const std::string& pointer, std::vector<Diagnostic>& out);

}  // namespace aura::task
