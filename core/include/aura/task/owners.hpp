// aura/task/owners.hpp -- who writes which field: the fields' owners and the monitors'
// declared writes (docs/world-model.md, Field owners; docs/configuration.md).
//
// A field may have owners, the monitor instances that alone may write it: "owners" on a
// state variable in state_schema.json, or the profile's "field_owners" map (any state
// variable, <object>.location, <object>.<attribute>, <agent>.status). load_task() checks
// both: the field exists, each owner is an enabled monitor of workflow_config. A monitor
// may declare what it writes ("writes" in its workflow_config entry); the replay monitor's
// writes follow from its config. aura-host --check warns when two enabled monitors write a
// field that has no owner.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "aura/json/diagnostic.hpp"
#include "aura/task/task.hpp"

namespace aura::task {

// The plugin name of the replay monitor, whose writes the host derives from its config.
inline constexpr const char* kReplayPlugin = "replay";

// The state variables a replay monitor instance writes: its config's "variables" when
// given, else every variable that has no owner or is owned by a replay instance.
std::vector<std::string> replay_variables(const Task& task, const PluginUse& replay);

// What each enabled monitor writes, by instance name: its "writes", and for a replay
// instance its variables and every DAG step ("steps.<id>"). Monitors that declare nothing
// are left out.
std::map<std::string, std::vector<std::string>> monitor_writes(const Task& task);

// aura-host --check: one warning per field that two or more enabled monitors write and
// that has no owner (file: the profile; pointer: the later writer's entry).
std::vector<Diagnostic> shared_write_warnings(const Task& task);

}  // namespace aura::task
