// aura/plugin/instance.hpp -- live plugin instances, one RAII wrapper per kind.
//
// An instance is created from a LoadedPlugin, an instance name and a config that the
// caller has validated (validate_config). The wrapper:
//  - holds a shared_ptr to its LoadedPlugin, so the library outlives the instance;
//  - serializes every call into the plugin with a mutex (plugin.h: calls into one
//    instance are serialized by the host);
//  - copies every string it receives before returning it;
//  - on a non-OK status reads the plugin's last_error and throws PluginCallError (or
//    PluginError create_failed from the constructor); a C++ exception that a badly
//    written plugin lets escape is caught here too, so nothing unwinds through the host;
//  - refuses emit_evidence after a monitor's stop returned (AURA_STOPPED), logging the
//    first refusal and counting all of them;
//  - stops (monitors) and destroys the plugin object in its destructor.
// THREAD: every member may be called from any thread; calls are serialized.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "aura/json/diagnostic.hpp"
#include "aura/plugin/errors.hpp"
#include "aura/plugin/host_services.hpp"
#include "aura/plugin/isolation.hpp"
#include "aura/plugin/library.hpp"

struct aura_host_context;  // defined by the host (instance.cpp); opaque to plugins

namespace aura::plugin {

// A call into an instance returned a non-OK status; what() names instance, plugin, call,
// status and the plugin's reason.
class PluginCallError : public PluginError {
 public:
  PluginCallError(aura_status status, const std::string& message)
      : PluginError(ErrorCode::call_failed, message), status_(status) {}
  aura_status status() const { return status_; }

 private:
  aura_status status_;
};

// Checks `config` against the plugin's schema; one Diagnostic per violation, located at
// `pointer` + "/config" + the violation's pointer in `file`.
std::vector<Diagnostic> validate_config(const LoadedPlugin& plugin, const nlohmann::json& config,
                                        const std::string& file, const std::string& pointer);

// Counters of one instance's host-service traffic.
struct EmitCounters {
  std::uint64_t accepted = 0;
  std::uint64_t refused_after_stop = 0;
  std::uint64_t invalid = 0;  // not a JSON object
};

class Instance {
 public:
  virtual ~Instance();
  Instance(const Instance&) = delete;
  Instance& operator=(const Instance&) = delete;

  const std::string& name() const { return name_; }
  const PluginInfo& plugin() const { return plugin_->info(); }
  EmitCounters emit_counters() const;
  // Process isolation (aura/plugin/isolation.hpp): the runner's state; nullopt for an
  // instance in the host's process. Any thread, also while a call is in flight.
  std::optional<IsolationState> isolation() const;
  // Process isolation, for a stop: when another call holds the instance longer than
  // `grace`, kills its runner at once (SIGKILL; that call then fails "killed by a stop
  // (<why>)") instead of waiting out its deadline, and returns true. False, doing nothing,
  // for an instance in the host's process or one that is free within `grace`. Any thread.
  bool interrupt_if_busy(std::chrono::milliseconds grace, const std::string& why);

 protected:
  // Creates the plugin object. Throws PluginError (wrong_kind, create_failed).
  Instance(std::shared_ptr<const LoadedPlugin> plugin, Kind expected, std::string name,
           const nlohmann::json& config, HostServices& services);

  // Runs `fn` under the instance lock; throws PluginCallError on non-OK.
  template <class Fn>
  void call(const char* what, Fn&& fn);
  // As call(), without the throw; for destructors.
  template <class Fn>
  aura_status call_noexcept(const char* what, Fn&& fn) noexcept;

  void set_stopped(bool stopped);
  aura_instance* self() const { return self_; }
  const LoadedPlugin& library() const { return *plugin_; }

 private:
  [[noreturn]] void fail(const char* what, aura_status status);

  std::shared_ptr<const LoadedPlugin> plugin_;  // first: released last
  std::string name_;
  std::unique_ptr<aura_host_context> context_;
  aura_host_api host_api_{};  // the table this instance's plugin gets: its host ABI's minor
  aura_instance* self_ = nullptr;
  mutable std::timed_mutex mutex_;
};

// A frame as the host hands it to monitors; pixels borrowed for the call.
struct FrameView {
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  std::uint32_t stride = 0;
  aura_pixel_format pixel_format = AURA_PIXEL_BGR8;
  std::int64_t timestamp_ns = 0;
  std::uint64_t sequence = 0;
  std::string_view stream;
  const std::uint8_t* data = nullptr;
};

class MonitorInstance : public Instance {
 public:
  MonitorInstance(std::shared_ptr<const LoadedPlugin> plugin, std::string name, const nlohmann::json& config,
                  HostServices& services);
  ~MonitorInstance() override;

  void start();
  void stop();  // afterwards emit_evidence from the plugin is refused with AURA_STOPPED
  bool running() const { return running_.load(); }
  void on_frame(const FrameView& frame);
  // False when the plugin does not take events (on_event absent).
  bool on_event(std::string_view event_json);
  // The plugin's scheduling needs; nullopt when it declares none (absent or empty).
  std::optional<nlohmann::json> capabilities();

 private:
  std::atomic<bool> running_{false};
};

struct RunStatus {
  std::int32_t state = AURA_RUN_RUNNING;
  double progress = 0.0;
  std::string message;
};

class SkillExecutorInstance : public Instance {
 public:
  SkillExecutorInstance(std::shared_ptr<const LoadedPlugin> plugin, std::string name,
                        const nlohmann::json& config, HostServices& services);

  nlohmann::json served();                             // {"executors": [...], "skills": [...]}
  std::uint64_t start(std::string_view invocation_json);  // PluginCallError with AURA_BUSY when busy
  RunStatus status(std::uint64_t run);
  void cancel(std::uint64_t run);
  // A maintenance request (plugin.h maintain, ABI 1.3), e.g. {"action":
  // "clear_protective_stop"}: the plugin's answer, parsed; nullopt when the plugin does not
  // offer maintain (its table predates 1.3 or leaves it NULL): "not supported". A refusal
  // is a PluginCallError with the plugin's status (AURA_BUSY, AURA_ERROR, ...) and reason.
  bool supports_maintain() const;
  std::optional<nlohmann::json> maintain(const nlohmann::json& request);
};

class DecisionEngineInstance : public Instance {
 public:
  DecisionEngineInstance(std::shared_ptr<const LoadedPlugin> plugin, std::string name,
                         const nlohmann::json& config, HostServices& services);

  std::string decide(std::string_view world_json);  // the decision JSON, copied
  void reset();
  // Whether the engine offers describe (ABI 1.4; NULL or absent = no).
  bool supports_describe() const;
  // The engine's description in `format` ("text", "dot"), copied; nullopt when it offers
  // no describe. Throws PluginCallError when it fails (AURA_NOT_SUPPORTED: not that format).
  std::optional<std::string> describe(std::string_view format);
};

// The aura_host_api table of this host's ABI version (an instance of a plugin loaded for an
// older host ABI gets it with that minor's struct_size).
const aura_host_api& host_api();

}  // namespace aura::plugin
