#include "aura/plugin/registry.hpp"

#include "aura/plugin/errors.hpp"

namespace aura::plugin {

std::shared_ptr<const LoadedPlugin> Registry::load(const std::string& name) {
  {
    std::lock_guard lock(mutex_);
    if (auto it = by_name_.find(name); it != by_name_.end()) return it->second;
  }
  return add(load_plugin_library(search_path_.find(name), name));
}

std::shared_ptr<const LoadedPlugin> Registry::load_file(const std::filesystem::path& path) {
  std::string stem = path.stem().string();
  if (stem.rfind("aura_", 0) == 0) stem = stem.substr(5);
  {
    std::lock_guard lock(mutex_);
    if (auto it = by_name_.find(stem); it != by_name_.end()) {
      std::error_code ec;
      if (std::filesystem::equivalent(it->second->info().path, path, ec)) return it->second;
    }
  }
  return add(load_plugin_library(path, stem));
}

std::shared_ptr<const LoadedPlugin> Registry::add(std::shared_ptr<const LoadedPlugin> plugin) {
  std::lock_guard lock(mutex_);
  const auto& info = plugin->info();
  auto [it, inserted] = by_name_.emplace(info.name, plugin);
  if (!inserted && it->second != plugin) {
    std::error_code ec;
    if (std::filesystem::equivalent(it->second->info().path, info.path, ec)) return it->second;
    throw PluginError(ErrorCode::duplicate_name,
                      "two plugins named \"" + info.name + "\":\n  " + it->second->info().path.string() + "\n  " +
                          info.path.string() +
                          "\nremove or rename all but one, or leave their directories out of the search path");
  }
  return it->second;
}

std::vector<PluginInfo> Registry::plugins() const {
  std::lock_guard lock(mutex_);
  std::vector<PluginInfo> out;
  for (const auto& [name, plugin] : by_name_) out.push_back(plugin->info());
  return out;
}

}  // namespace aura::plugin
