// aura/plugin/isolation.hpp -- plugins in their own process (workflow_config
// "isolation": "process"): monitors, skill executors and decision engines alike.
//
// load_isolated_plugin() starts aura-plugin-runner once to load and negotiate the
// unmodified .so there (the same checks as load_plugin_library) and to describe it; the
// LoadedPlugin it returns is a proxy: its C ABI tables are host functions that forward
// each call to a runner process of the instance's own. An instance of its kind is created
// from it as from any plugin, with the config isolated_config() wraps (the plugin gets the
// use's own config). The plugin cannot tell the difference: its host-service calls (log,
// now_ns, emit_evidence, read_*, model_chat) come back to the host's table of that
// instance; frames go through shared memory.
// Faults: a runner that dies (signal or exit) during a call, a call past the deadline
// (the runner is killed), or a runner over its memory limit (killed) fail that call with
// AURA_ERROR and leave the instance "down"; the next call after the backoff
// (restart_backoff_s, doubling with each restart) starts a new runner, creates the plugin
// again with the same config (and starts it, a monitor that was started), up to
// max_restarts; every fault and restart is logged (spdlog) with the signal or the reason.
// A restarted plugin starts from its config: what it held (an executor's runs and its
// simulated arm, an engine's timers) is gone. Nothing throws across the C ABI.
// THREAD: isolation_state() from any thread; the rest as plugin.h.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "aura/plugin/library.hpp"
#include "aura/task/workflow_config.hpp"

namespace aura::plugin {

struct IsolationState {
  std::int64_t pid = 0;       // the current runner; 0 while down
  bool down = false;          // the last call faulted and no runner has replaced it yet
  bool retry_due = false;     // down, a restart is left, and its backoff has passed
  bool gave_up = false;       // down for good: max_restarts used
  int restarts = 0;
  int max_restarts = 0;
  double deadline_s = 0;
  std::vector<std::string> faults;  // every fault, oldest first, with the signal or reason
};

// Loads `path` in a runner to describe it. Throws PluginError (what load_plugin_library
// throws, as the runner reported it; not_a_plugin when the runner cannot be started;
// wrong_kind when the plugin is not a `kind`).
std::shared_ptr<const LoadedPlugin> load_isolated_plugin(const std::filesystem::path& path,
                                                         const std::string& expected_name, Kind kind);

// The config a MonitorInstance of an isolated plugin is created with: the use's config
// and what the runner needs (the file, the instance name, the isolation settings).
nlohmann::json isolated_config(const LoadedPlugin& isolated, const std::string& instance,
                               const nlohmann::json& config, const task::Isolation& isolation);

// The state of an instance of an isolated plugin (`self` is its aura_instance).
IsolationState isolation_state(aura_instance* self);

// Kills the current runner of an isolated instance now (SIGKILL), from any thread, while a
// call may be in flight: that call fails with "killed by a stop (<why>)". False when no
// runner is up.
bool kill_isolated_runner(aura_instance* self, const std::string& why);

// The runner executable: $AURA_PLUGIN_RUNNER, else aura-plugin-runner beside the running
// executable, else <executable dir>/../bin/aura-plugin-runner.
std::filesystem::path plugin_runner_path();

}  // namespace aura::plugin
