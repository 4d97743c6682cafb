// aura/plugin/registry.hpp -- the plugins loaded by this process, by name.
//
// load(name) finds aura_<name>.so on the search path, loads and negotiates it once and
// keeps it; later loads of the same name return the same LoadedPlugin. A second file
// declaring a name already registered is refused (two plugins with one name).
// THREAD: safe to use from several threads.
#pragma once

#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "aura/plugin/library.hpp"
#include "aura/plugin/search_path.hpp"

namespace aura::plugin {

class Registry {
 public:
  explicit Registry(SearchPath search_path) : search_path_(std::move(search_path)) {}

  // Throws PluginError (not_found, not_a_plugin, abi_major_mismatch, newer_minor,
  // missing_function, invalid_descriptor, duplicate_name).
  std::shared_ptr<const LoadedPlugin> load(const std::string& name);

  // Loads one file directly (its name taken from the file name). Same errors.
  std::shared_ptr<const LoadedPlugin> load_file(const std::filesystem::path& path);

  // What is registered, by name.
  std::vector<PluginInfo> plugins() const;

  const SearchPath& search_path() const { return search_path_; }

 private:
  std::shared_ptr<const LoadedPlugin> add(std::shared_ptr<const LoadedPlugin> plugin);

  SearchPath search_path_;
  mutable std::mutex mutex_;
  std::map<std::string, std::shared_ptr<const LoadedPlugin>> by_name_;
};

}  // namespace aura::plugin
