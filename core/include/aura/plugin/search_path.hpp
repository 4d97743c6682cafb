// aura/plugin/search_path.hpp -- where plugins are looked for, in order.
//
//   1. <task dir>/plugins                 ("task plugins/")
//   2. every --plugin-path, in the order given   ("--plugin-path")
//   3. every entry of AURA_PLUGIN_PATH (colon-separated)   ("AURA_PLUGIN_PATH")
//   4. <directory of the executable>/../lib/aura/plugins   ("installed plugins"), the
//      same relative place in the build tree and in an install prefix.
// A plugin called <name> is the file aura_<name>.so. Finding it in two different
// directories is an error (two plugins with one name), so which one runs never depends on
// the order of the search path silently.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace aura::plugin {

struct SearchDir {
  std::filesystem::path path;
  std::string origin;  // why it is searched, e.g. "--plugin-path"
};

class SearchPath {
 public:
  SearchPath() = default;
  explicit SearchPath(std::vector<SearchDir> dirs) : dirs_(std::move(dirs)) {}

  // The standard order above. `aura_plugin_path` is the value of AURA_PLUGIN_PATH (read
  // by the caller, so this stays a pure function); `executable` the running program.
  static SearchPath standard(const std::optional<std::filesystem::path>& task_dir,
                             const std::vector<std::filesystem::path>& plugin_paths,
                             const std::string& aura_plugin_path, const std::filesystem::path& executable);

  // standard() with AURA_PLUGIN_PATH from the environment and the running executable.
  static SearchPath from_environment(const std::optional<std::filesystem::path>& task_dir,
                                     const std::vector<std::filesystem::path>& plugin_paths);

  const std::vector<SearchDir>& dirs() const { return dirs_; }

  // The file of plugin `name`. Throws PluginError not_found (naming every directory
  // searched) or duplicate_name (naming both files).
  std::filesystem::path find(const std::string& name) const;

  // Every aura_*.so in every directory, in search order, then by file name.
  std::vector<std::filesystem::path> all_plugin_files() const;

 private:
  std::vector<SearchDir> dirs_;
};

// The running program's path (Boost.DLL program_location).
std::filesystem::path current_executable();

}  // namespace aura::plugin
