// aura/host/host_commands.hpp -- the commands of aura-host, as library functions.
//
// aura-host's main only parses its command line and calls these; each writes its normal
// output to `out`, its errors to `err`, and returns the process exit code. Later areas
// add their commands beside these (task summary, DAG export, the runtime).
#pragma once

#include <filesystem>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "aura/json/diagnostic.hpp"
#include "aura/plugin/search_path.hpp"
#include "aura/task/workflow_config.hpp"

namespace aura::host {

// The AURA version this host was built from ("0.1.0").
const char* host_version();

struct HostOptions {
  std::optional<std::filesystem::path> task_dir;
  std::vector<std::filesystem::path> plugin_paths;  // --plugin-path, in order
};

// The task profile as far as plugins are concerned: its JSON and workflow_config.
struct ProfileWorkflow {
  std::filesystem::path file;  // the profile that was read
  nlohmann::json profile;
  task::WorkflowConfig workflow;
};

// Reads <task_dir>/task_profile.json and parses its "workflow_config". Every problem is
// appended to `out` (file, line:column or JSON pointer). The full task loader
// (aura/task/loader.hpp) supersedes this once it exists; this reads only what the plugin
// host needs.
ProfileWorkflow read_profile_workflow(const std::filesystem::path& task_dir, std::vector<Diagnostic>& out);

// aura-host --list-plugins: every aura_*.so on the search path with name, kind, version,
// path, or why it cannot be loaded. Exit code 0, or 1 when any file failed.
int list_plugins(const HostOptions& options, std::ostream& out, std::ostream& err);

// aura-host --task DIR --check: loads and creates every enabled plugin of the task, prints
// the instance table, then every error. Exit code 0 only when everything loaded.
int check_task(const HostOptions& options, std::ostream& out, std::ostream& err);

}  // namespace aura::host
