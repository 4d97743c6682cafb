// aura/host/host_commands.hpp -- the commands of aura-host, as library functions.
//
// aura-host's main only parses its command line and calls these; each writes its normal
// output to `out`, its errors to `err`, and returns the process exit code. Later areas
// add their commands beside these (task summary, DAG export, the runtime).
#pragma once

#include <filesystem>
#include <optional>
#include <ostream>
#include <vector>

namespace aura::host {

// The AURA version this host was built from ("0.1.0").
const char* host_version();

struct HostOptions {
  std::optional<std::filesystem::path> task_dir;  // adds the task's plugins/ to the search path
  std::vector<std::filesystem::path> plugin_paths;  // --plugin-path, in order
};

// aura-host --list-plugins: every aura_*.so on the search path with name, kind, version,
// path, or why it cannot be loaded. Exit code 0, or 1 when any file failed.
int list_plugins(const HostOptions& options, std::ostream& out, std::ostream& err);

}  // namespace aura::host
