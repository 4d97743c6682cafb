// Loading one plugin shared object and negotiating with it (see aura/plugin/library.hpp).
#define BOOST_DLL_USE_STD_FS
#include "aura/plugin/library.hpp"

#include <dlfcn.h>

#include <algorithm>
#include <cstddef>
#include <cstring>
#include <regex>
#include <stdexcept>
#include <system_error>

#include <boost/dll/shared_library.hpp>

#include "aura/plugin/errors.hpp"

namespace aura::plugin {

struct LoadedPlugin::Library {
  boost::dll::shared_library handle;
};

LoadedPlugin::LoadedPlugin(std::unique_ptr<Library> library, PluginInfo info, aura::json::Schema schema)
    : library_(std::move(library)), info_(std::move(info)), schema_(std::move(schema)) {}

// Members are destroyed in reverse order; library_ is declared first, so the library is
// closed after everything else here. Instances keep this object alive.
LoadedPlugin::~LoadedPlugin() = default;

std::shared_ptr<LoadedPlugin> LoadedPlugin::make_isolated(PluginInfo info, aura::json::Schema schema) {
  std::shared_ptr<LoadedPlugin> plugin(new LoadedPlugin(nullptr, std::move(info), std::move(schema)));
  plugin->isolated_ = true;
  return plugin;
}

std::string plugin_file_name(const std::string& name) { return "aura_" + name + ".so"; }

namespace {

// How much of each table a host of `minor` knows; what was appended later is absent.
std::size_t known_size(const aura_plugin_descriptor*, std::uint32_t minor) {
  return minor < 4 ? offsetof(aura_plugin_descriptor, create_with_error) : sizeof(aura_plugin_descriptor);
}
std::size_t known_size(const aura_monitor_api*, std::uint32_t) { return sizeof(aura_monitor_api); }
std::size_t known_size(const aura_skill_executor_api*, std::uint32_t minor) {
  return minor < 3 ? offsetof(aura_skill_executor_api, maintain) : sizeof(aura_skill_executor_api);
}
std::size_t known_size(const aura_decision_engine_api*, std::uint32_t minor) {
  return minor < 4 ? offsetof(aura_decision_engine_api, describe) : sizeof(aura_decision_engine_api);
}

// Copies the first struct_size bytes of a plugin table (at most what a host of `minor`
// knows) into a zeroed full-size struct: fields the plugin's (older, smaller) struct does
// not have, or the host does not know, read as NULL.
template <class T>
T normalized(const T* table, std::uint32_t minor) {
  T out{};
  if (table == nullptr) return out;
  const std::size_t n = std::min<std::size_t>({table->struct_size, sizeof(T), known_size(table, minor)});
  std::memcpy(static_cast<void*>(&out), table, n);
  out.struct_size = static_cast<std::uint32_t>(n);
  return out;
}

std::string version_text(std::uint32_t major, std::uint32_t minor) {
  return std::to_string(major) + "." + std::to_string(minor);
}

class Checker {
 public:
  Checker(std::string plugin, const std::filesystem::path& path, HostAbi host)
      : prefix_("plugin \"" + plugin + "\" (" + path.string() + ")"), host_(version_text(host.major, host.minor)) {}

  template <class T>
  void field(T* value, const char* table, const char* name) const {
    if (value == nullptr) {
      throw PluginError(ErrorCode::missing_function,
                        prefix_ + ": required " + std::string(table) + "." + name +
                            " is missing (NULL or beyond the struct_size the plugin was built with); "
                            "the plugin is incomplete, rebuild it against the AURA SDK " + host_);
    }
  }

  [[noreturn]] void invalid(const std::string& what) const {
    throw PluginError(ErrorCode::invalid_descriptor, prefix_ + ": " + what);
  }

 private:
  std::string prefix_;
  std::string host_;
};

Kind kind_of(aura_plugin_kind kind, const Checker& check) {
  switch (kind) {
    case AURA_KIND_MONITOR:
      return Kind::monitor;
    case AURA_KIND_SKILL_EXECUTOR:
      return Kind::skill_executor;
    case AURA_KIND_DECISION_ENGINE:
      return Kind::decision_engine;
    default:
      check.invalid("unknown plugin kind " + std::to_string(kind) +
                    " (expected 1 monitor, 2 skill executor or 3 decision engine)");
  }
}

// RTLD_NODELETE: a plugin's code stays mapped until the process exits, after its last
// instance is gone. Libraries a plugin links keep what it created in their own statics,
// destroyed only at exit: OMPL's planner self-configuration map holds a weak reference
// whose control block's code is the plugin's, and releasing it after an unmap crashed the
// process at exit.
constexpr auto kNoDelete = static_cast<boost::dll::load_mode::type>(RTLD_NODELETE);

boost::dll::shared_library open_library(const std::filesystem::path& path) {
  std::error_code ec;
  boost::dll::shared_library lib(
      path, boost::dll::load_mode::rtld_now | boost::dll::load_mode::rtld_local | kNoDelete, ec);
  if (ec) {
    throw PluginError(ErrorCode::not_a_plugin, path.string() + " is not an AURA plugin: it cannot be loaded (" +
                                                   ec.message() + ")");
  }
  return lib;
}

void check_host_abi(HostAbi host) {
  if (host.major != AURA_ABI_VERSION_MAJOR || host.minor > AURA_ABI_VERSION_MINOR)
    throw std::invalid_argument("load_plugin_library: this host can present ABI " +
                                version_text(AURA_ABI_VERSION_MAJOR, 0) + " to " +
                                version_text(AURA_ABI_VERSION_MAJOR, AURA_ABI_VERSION_MINOR) + ", not " +
                                version_text(host.major, host.minor));
}

// Calls the library's entry point: the descriptor it returns for `host`, checked to be one.
const aura_plugin_descriptor* enter(const boost::dll::shared_library& handle, const std::filesystem::path& path,
                                    HostAbi host) {
  if (!handle.has(AURA_PLUGIN_ENTRY_NAME)) {
    throw PluginError(ErrorCode::not_a_plugin, path.string() + " is not an AURA plugin: it does not export " +
                                                   AURA_PLUGIN_ENTRY_NAME +
                                                   " (build it with aura_add_plugin() or AURA_PLUGIN(T))");
  }
  auto entry = handle.get<std::remove_pointer_t<aura_plugin_entry_fn>>(AURA_PLUGIN_ENTRY_NAME);
  const aura_plugin_descriptor* raw = nullptr;
  try {
    raw = entry(host.major, host.minor);
  } catch (...) {
    throw PluginError(ErrorCode::not_a_plugin,
                      path.string() + ": its entry point threw a C++ exception across the C ABI");
  }
  const std::string host_version = version_text(host.major, host.minor);
  if (raw == nullptr) {
    throw PluginError(ErrorCode::not_a_plugin,
                      path.string() + " refused this host: its entry returned no descriptor for AURA ABI " +
                          host_version +
                          " (the plugin was probably built for another ABI major; rebuild it against the AURA SDK " +
                          host_version + ")");
  }
  // The first fields (struct_size, abi_major, abi_minor) exist in every ABI version.
  if (raw->struct_size < offsetof(aura_plugin_descriptor, kind)) {
    throw PluginError(ErrorCode::not_a_plugin, path.string() + " is not an AURA plugin: its descriptor is " +
                                                   std::to_string(raw->struct_size) +
                                                   " bytes, too small to hold even the ABI version");
  }
  return raw;
}

// The plugin's ABI against the host's: the same major, and a required minor it provides.
void check_abi_version(const aura_plugin_descriptor* raw_ptr, const std::string& where, HostAbi host) {
  const aura_plugin_descriptor& raw = *raw_ptr;
  const std::string host_version = version_text(host.major, host.minor);
  if (raw.abi_major != host.major) {
    throw PluginError(ErrorCode::abi_major_mismatch,
                      where + " was built for AURA ABI " + version_text(raw.abi_major, raw.abi_minor) +
                          " but this host speaks ABI " + host_version +
                          "; major versions must match: rebuild the plugin against the AURA SDK " +
                          std::to_string(host.major) + ".x");
  }
  if (raw.abi_minor > host.minor) {
    const std::uint32_t sdk = AURA_HAS_FIELD(raw_ptr, aura_plugin_descriptor, sdk_abi_minor) ? raw.sdk_abi_minor : 0;
    throw PluginError(ErrorCode::newer_minor,
                      where + " needs AURA ABI " + version_text(raw.abi_major, raw.abi_minor) +
                          (sdk ? " (built with SDK " + version_text(raw.abi_major, sdk) + ")" : std::string()) +
                          " but this host provides only " + host_version + ": upgrade aura-host to ABI " +
                          version_text(raw.abi_major, raw.abi_minor) +
                          " or later, or use a build of the plugin that needs at most " + host_version);
  }
}

// The descriptor's name, checked against its pattern and the file name it was found under.
std::string checked_name(const aura_plugin_descriptor& d, const Checker& check, const std::filesystem::path& path,
                         const std::string& expected_name) {
  check.field(d.name, "descriptor", "name");
  const std::string name = d.name;
  static const std::regex kName("^[a-z0-9_]+$");
  if (!std::regex_match(name, kName)) check.invalid("its name \"" + name + "\" is not [a-z0-9_]+");
  if (!expected_name.empty() && name != expected_name) {
    throw PluginError(ErrorCode::invalid_descriptor,
                      path.string() + " declares the plugin name \"" + name + "\" but its file name says \"" +
                          expected_name + "\"; rename the file to " + plugin_file_name(name) +
                          " or fix the descriptor");
  }
  return name;
}

// What the host shows of the plugin, its config schema parsed; the required fields checked.
PluginInfo describe(const aura_plugin_descriptor& d, const std::string& name, const Checker& named,
                    const std::filesystem::path& path) {
  named.field(d.version, "descriptor", "version");
  named.field(d.config_schema, "descriptor", "config_schema");
  if (!d.create_with_error) named.field(d.create, "descriptor", "create");
  named.field(d.destroy, "descriptor", "destroy");
  named.field(d.last_error, "descriptor", "last_error");
  PluginInfo info;
  info.name = name;
  info.version = d.version;
  info.description = d.description ? d.description : "";
  info.kind = kind_of(d.kind, named);
  info.abi_major = d.abi_major;
  info.abi_minor = d.abi_minor;
  info.sdk_abi_minor = d.sdk_abi_minor;
  info.path = std::filesystem::absolute(path).lexically_normal();
  try {
    info.config_schema = nlohmann::json::parse(d.config_schema);
  } catch (const nlohmann::json::exception& e) {
    named.invalid(std::string("its config_schema is not JSON: ") + e.what());
  }
  const int tables = (d.monitor != nullptr) + (d.skill_executor != nullptr) + (d.decision_engine != nullptr);
  if (tables != 1) {
    named.invalid("exactly one of monitor, skill_executor, decision_engine must be set, found " +
                  std::to_string(tables));
  }
  return info;
}

aura::json::Schema compiled_schema(const nlohmann::json& schema, const Checker& named) {
  try {
    return aura::json::Schema::compile(schema);
  } catch (const std::invalid_argument& e) {
    named.invalid(std::string("its config_schema is not a usable JSON Schema: ") + e.what());
  }
}

// The kind's function table, normalized to the host's minor, its required functions checked.
struct Tables {
  aura_monitor_api monitor{};
  aura_skill_executor_api skill_executor{};
  aura_decision_engine_api decision_engine{};
};

Tables bind_tables(const aura_plugin_descriptor& d, Kind kind, const Checker& named, HostAbi host) {
  Tables t;
  switch (kind) {
    case Kind::monitor:
      named.field(d.monitor, "descriptor", "monitor");
      t.monitor = normalized(d.monitor, host.minor);
      named.field(t.monitor.start, "monitor", "start");
      named.field(t.monitor.stop, "monitor", "stop");
      named.field(t.monitor.on_frame, "monitor", "on_frame");
      break;
    case Kind::skill_executor:
      named.field(d.skill_executor, "descriptor", "skill_executor");
      t.skill_executor = normalized(d.skill_executor, host.minor);
      named.field(t.skill_executor.served, "skill_executor", "served");
      named.field(t.skill_executor.start, "skill_executor", "start");
      named.field(t.skill_executor.status, "skill_executor", "status");
      named.field(t.skill_executor.cancel, "skill_executor", "cancel");
      break;
    case Kind::decision_engine:
      named.field(d.decision_engine, "descriptor", "decision_engine");
      t.decision_engine = normalized(d.decision_engine, host.minor);
      named.field(t.decision_engine.decide, "decision_engine", "decide");
      named.field(t.decision_engine.reset, "decision_engine", "reset");
      break;
  }
  return t;
}

}  // namespace

std::shared_ptr<const LoadedPlugin> load_plugin_library(const std::filesystem::path& path,
                                                        const std::string& expected_name, HostAbi host) {
  check_host_abi(host);
  auto library = std::make_unique<LoadedPlugin::Library>();
  library->handle = open_library(path);
  const aura_plugin_descriptor* raw = enter(library->handle, path, host);
  const std::string label = expected_name.empty() ? path.filename().string() : expected_name;
  check_abi_version(raw, "plugin \"" + label + "\" (" + path.string() + ")", host);

  const aura_plugin_descriptor d = normalized(raw, host.minor);
  const std::string name = checked_name(d, Checker(label, path, host), path, expected_name);
  const Checker named(name, path, host);
  PluginInfo info = describe(d, name, named, path);
  aura::json::Schema schema = compiled_schema(info.config_schema, named);

  const Tables tables = bind_tables(d, info.kind, named, host);

  std::shared_ptr<LoadedPlugin> plugin(new LoadedPlugin(std::move(library), std::move(info), std::move(schema)));
  plugin->descriptor_ = d;
  plugin->host_abi_ = host;
  plugin->monitor_ = tables.monitor;
  plugin->skill_executor_ = tables.skill_executor;
  plugin->decision_engine_ = tables.decision_engine;
  return plugin;
}

}  // namespace aura::plugin
