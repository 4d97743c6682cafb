// aura/runtime/runtime.hpp -- one run of a task: the sense-decide-act cycle (paper §3.5.1).
//
// Each cycle: take the next frame set from the source; deliver its events; run the due
// monitors (fast ones awaited on the worker pool, slow ones per the clock mode, see
// monitor_runner.hpp); release deferred evidence that is due; poll the running skill and,
// when it finished, apply its effects; fold all evidence through the world model's single
// writer; ask the decision engine when the digest changed, an event or run completion
// happened, or the decide timer is due; act on the decision (dispatch, cancel, speak,
// complete); stop at a terminal DAG step (once the robot is idle), an error, the cycle
// limit, the end of the source, or a signal.
//
// Offline runs are deterministic: with the same source, plugins and recorded model
// answers, decisions.jsonl, evidence.jsonl, snapshots.jsonl and predicted_track.json are
// byte-identical (summary.json too, except its "timing" section).
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "aura/plugin/registry.hpp"
#include "aura/source/frame_source.hpp"
#include "aura/runtime/run_options.hpp"
#include "aura/runtime/runtime_control.hpp"
#include "aura/runtime/runtime_services.hpp"
#include "aura/task/task.hpp"
#include "aura/world/world_model.hpp"

namespace aura::runtime {

// The source types the cycle reads (aura/source), by the short names the runtime uses.
using source::FrameSet;
using source::FrameSource;
using source::RobotObservation;
using source::SourceInfo;
using source::SourceOptions;
using source::StreamFrame;

// How a run ended.
struct RunResult {
  std::string stopped_by;  // terminal | source_end | max_cycles | signal | error
  std::string error;       // set when stopped_by == "error"
  std::uint64_t cycles = 0;
  nlohmann::json summary;  // what summary.json holds
  std::optional<std::filesystem::path> annotations;  // the episode source's annotations.json
  std::optional<nlohmann::json> ground_truth;        // annotations the source made itself (the twin)
  // Monitors whose call never returned (abandoned): the run ended without stopping them.
  std::vector<std::string> hung_monitors;
  int signal = 0;  // the signal that ended the run (stopped_by "signal"), 0 when none did
  // 1 on an error or a hung monitor; else 128 + the signal (130 SIGINT, 143 SIGTERM), as a
  // shell reports an interrupted command; else 0.
  int exit_code() const {
    if (stopped_by == "error" || !hung_monitors.empty()) return 1;
    return signal > 0 ? 128 + signal : 0;
  }
};

class Runtime {
 public:
  // Loads and creates every enabled plugin of the task's workflow_config and opens the
  // source. Throws std::runtime_error with every problem when anything cannot start.
  Runtime(const task::Task& task, RunOptions options, plugin::Registry& registry);
  ~Runtime();
  Runtime(const Runtime&) = delete;
  Runtime& operator=(const Runtime&) = delete;

  // Plugs a model service in behind host->model_chat (before run()).
  void set_model_chat(ModelChatFn fn);

  RunResult run();

  // Commands from other threads (REST API) and the published status; valid for the
  // Runtime's lifetime.
  RuntimeControl& control();
  // The world model, for readers of its published snapshots (any thread).
  const world::WorldModel& world() const;
  // What the source is (kind, rate, length, the episode's annotations); immutable.
  const SourceInfo& source_info() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace aura::runtime
