// aura/plugin/library.hpp -- one plugin shared object, loaded and negotiated.
//
// load_plugin_library() opens the file with Boost.DLL, calls its entry with the host's
// ABI version, and checks the answer once: versions (major must match; a plugin that
// requires a newer minor than the host's is refused), kind, name, every required function,
// and the config schema (compiled here). Tables are copied into full-size,
// zero-initialised structs so that a field beyond the plugin's struct_size, or appended
// after the host's minor, reads as absent (NULL) everywhere afterwards.
//
// OWNERSHIP: a LoadedPlugin owns the library handle. Everything that came from the
// library (instances, descriptor strings, function pointers) must hold a
// shared_ptr<const LoadedPlugin>, so the library is unloaded only after the last of them.
// THREAD: immutable after loading; safe to share between threads.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>

#include <aura/plugin.h>

#include "aura/json/schema.hpp"
#include "aura/task/workflow_config.hpp"

namespace aura::plugin {

// What a plugin is (monitor, skill executor, decision engine) is the task configuration's
// vocabulary (aura/task/workflow_config.hpp); the plugin area reads it.
using task::Kind;

struct PluginInfo {
  std::string name;
  std::string version;
  std::string description;
  Kind kind = Kind::monitor;
  std::uint32_t abi_major = 0;
  std::uint32_t abi_minor = 0;      // the minor the plugin requires
  std::uint32_t sdk_abi_minor = 0;  // the SDK minor it was built with (0: not said, before 1.4)
  std::filesystem::path path;  // absolute
  nlohmann::json config_schema;
};

// The ABI version a host presents to plugins: this build's, or (tests) an older minor of
// the same major, to see what a plugin does on an older host.
struct HostAbi {
  std::uint32_t major = AURA_ABI_VERSION_MAJOR;
  std::uint32_t minor = AURA_ABI_VERSION_MINOR;
};

class LoadedPlugin {
 public:
  ~LoadedPlugin();
  LoadedPlugin(const LoadedPlugin&) = delete;
  LoadedPlugin& operator=(const LoadedPlugin&) = delete;

  const PluginInfo& info() const { return info_; }
  // The host ABI it was loaded for (instances give it the host table of that minor).
  const HostAbi& host_abi() const { return host_abi_; }
  const aura::json::Schema& config_schema() const { return schema_; }

  // Normalised copies: fields beyond the plugin's struct_size are NULL.
  const aura_plugin_descriptor& descriptor() const { return descriptor_; }
  const aura_monitor_api& monitor() const { return monitor_; }
  const aura_skill_executor_api& skill_executor() const { return skill_executor_; }
  const aura_decision_engine_api& decision_engine() const { return decision_engine_; }

  struct Library;  // the Boost.DLL handle (implementation detail)

  // A proxy whose tables forward to aura-plugin-runner processes (aura/plugin/isolation.hpp);
  // it holds no library handle.
  bool isolated() const { return isolated_; }

 private:
  friend std::shared_ptr<const LoadedPlugin> load_plugin_library(const std::filesystem::path&,
                                                                 const std::string&, HostAbi);
  friend std::shared_ptr<const LoadedPlugin> load_isolated_plugin(const std::filesystem::path&, const std::string&,
                                                                  Kind);
  LoadedPlugin(std::unique_ptr<Library> library, PluginInfo info, aura::json::Schema schema);
  // A proxy without a library handle (isolated_proxy.cpp fills its tables).
  static std::shared_ptr<LoadedPlugin> make_isolated(PluginInfo info, aura::json::Schema schema);

  std::unique_ptr<Library> library_;  // first member: destroyed last
  PluginInfo info_;
  aura::json::Schema schema_;
  HostAbi host_abi_;
  aura_plugin_descriptor descriptor_{};
  aura_monitor_api monitor_{};
  aura_skill_executor_api skill_executor_{};
  aura_decision_engine_api decision_engine_{};
  bool isolated_ = false;
};

// Loads and negotiates `path` for a host of ABI `host` (this build's by default; a minor
// newer than this build's is refused with std::invalid_argument). `expected_name` (may be
// empty) is the name the file was found under; a descriptor naming itself differently is
// refused. Throws PluginError.
std::shared_ptr<const LoadedPlugin> load_plugin_library(const std::filesystem::path& path,
                                                        const std::string& expected_name, HostAbi host = {});

// The file name a plugin called `name` has: "aura_<name>.so".
std::string plugin_file_name(const std::string& name);

}  // namespace aura::plugin
