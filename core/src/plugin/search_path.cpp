// The plugin search path (see aura/plugin/search_path.hpp).
#define BOOST_DLL_USE_STD_FS
#include "aura/plugin/search_path.hpp"

#include <algorithm>
#include <cstdlib>
#include <system_error>

#include <boost/dll/runtime_symbol_info.hpp>

#include "aura/plugin/errors.hpp"
#include "aura/plugin/library.hpp"

namespace aura::plugin {
namespace {

namespace fs = std::filesystem;

bool is_plugin_file(const fs::path& p) {
  const std::string f = p.filename().string();
  return f.size() > 8 && f.rfind("aura_", 0) == 0 && p.extension() == ".so";
}

bool same_file(const fs::path& a, const fs::path& b) {
  std::error_code ec;
  return fs::equivalent(a, b, ec) && !ec;
}

}  // namespace

SearchPath SearchPath::standard(const std::optional<fs::path>& task_dir, const std::vector<fs::path>& plugin_paths,
                                const std::string& aura_plugin_path, const fs::path& executable) {
  std::vector<SearchDir> dirs;
  if (task_dir) dirs.push_back({*task_dir / "plugins", "task plugins/"});
  for (const auto& p : plugin_paths) dirs.push_back({p, "--plugin-path"});
  std::size_t begin = 0;
  while (begin <= aura_plugin_path.size()) {
    std::size_t end = aura_plugin_path.find(':', begin);
    if (end == std::string::npos) end = aura_plugin_path.size();
    if (end > begin) dirs.push_back({aura_plugin_path.substr(begin, end - begin), "AURA_PLUGIN_PATH"});
    begin = end + 1;
  }
  if (!executable.empty()) {
    dirs.push_back({(executable.parent_path() / ".." / "lib" / "aura" / "plugins").lexically_normal(),
                    "installed plugins"});
  }
  for (auto& d : dirs) {
    std::error_code ec;
    const fs::path abs = fs::absolute(d.path, ec);
    if (!ec) d.path = abs.lexically_normal();
  }
  return SearchPath(std::move(dirs));
}

SearchPath SearchPath::from_environment(const std::optional<fs::path>& task_dir,
                                        const std::vector<fs::path>& plugin_paths) {
  const char* env = std::getenv("AURA_PLUGIN_PATH");
  return standard(task_dir, plugin_paths, env ? env : "", current_executable());
}

fs::path SearchPath::find(const std::string& name) const {
  const std::string file = plugin_file_name(name);
  std::vector<fs::path> found;
  for (const auto& dir : dirs_) {
    const fs::path candidate = dir.path / file;
    std::error_code ec;
    if (!fs::is_regular_file(candidate, ec)) continue;
    const bool seen = std::any_of(found.begin(), found.end(), [&](const fs::path& f) { return same_file(f, candidate); });
    if (!seen) found.push_back(candidate);
  }
  if (found.size() == 1) return found.front();
  if (found.empty()) {
    std::string message = "plugin \"" + name + "\" not found: no " + file + " in any of these directories:";
    for (const auto& dir : dirs_) {
      std::error_code ec;
      const bool exists = fs::is_directory(dir.path, ec);
      message += "\n  " + dir.path.string() + " (" + dir.origin + (exists ? "" : ", does not exist") + ")";
    }
    message += "\nbuild or install the plugin there, or add its directory with --plugin-path or AURA_PLUGIN_PATH";
    throw PluginError(ErrorCode::not_found, message);
  }
  std::string message = "two plugins named \"" + name + "\":";
  for (const auto& f : found) message += "\n  " + f.string();
  message += "\nremove or rename all but one, or leave their directories out of the search path";
  throw PluginError(ErrorCode::duplicate_name, message);
}

std::vector<fs::path> SearchPath::all_plugin_files() const {
  std::vector<fs::path> out;
  for (const auto& dir : dirs_) {
    std::error_code ec;
    std::vector<fs::path> here;
    for (fs::directory_iterator it(dir.path, ec), end; !ec && it != end; it.increment(ec)) {
      if (is_plugin_file(it->path()) && it->is_regular_file(ec)) here.push_back(it->path());
    }
    std::sort(here.begin(), here.end());
    for (auto& p : here) {
      if (std::none_of(out.begin(), out.end(), [&](const fs::path& f) { return same_file(f, p); })) {
        out.push_back(std::move(p));
      }
    }
  }
  return out;
}

fs::path current_executable() {
  std::error_code ec;
  fs::path p = boost::dll::program_location(ec);
  return ec ? fs::path() : p;
}

}  // namespace aura::plugin
