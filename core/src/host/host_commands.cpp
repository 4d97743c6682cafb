#include "aura/host/host_commands.hpp"

#include "aura/plugin/errors.hpp"
#include "aura/plugin/registry.hpp"
#include "aura/plugin/search_path.hpp"

namespace aura::host {
namespace {

namespace fs = std::filesystem;

}  // namespace

const char* host_version() { return AURA_VERSION; }

int list_plugins(const HostOptions& options, std::ostream& out, std::ostream& err) {
  const plugin::SearchPath search = plugin::SearchPath::from_environment(options.task_dir, options.plugin_paths);
  out << "search path:\n";
  for (const auto& dir : search.dirs()) {
    std::error_code ec;
    out << "  " << dir.path.string() << " (" << dir.origin << (fs::is_directory(dir.path, ec) ? "" : ", does not exist")
        << ")\n";
  }
  plugin::Registry registry(search);
  int failures = 0;
  for (const auto& file : search.all_plugin_files()) {
    try {
      registry.load_file(file);
    } catch (const plugin::PluginError& e) {
      err << "error: " << e.what() << '\n';
      ++failures;
    }
  }
  const auto plugins = registry.plugins();
  out << plugins.size() << " plugin(s)\n";
  for (const auto& p : plugins) {
    out << "  " << p.name << "  " << to_string(p.kind) << "  " << p.version << "  ABI " << p.abi_major << '.'
        << p.abi_minor << "  " << p.path.string() << '\n';
    if (!p.description.empty()) out << "      " << p.description << '\n';
  }
  return failures == 0 ? 0 : 1;
}

}  // namespace aura::host
