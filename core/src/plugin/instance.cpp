// Live plugin instances and the host side of aura_host_api (see aura/plugin/instance.hpp).
#include "aura/plugin/instance.hpp"

#include <atomic>
#include <cstddef>
#include <cstring>
#include <optional>
#include <utility>

#include <spdlog/spdlog.h>

#include "aura/json/diagnostic.hpp"
#include "aura/plugin/host_values.hpp"

// The per-instance context plugins pass back to host services. Lives (owned by the
// Instance) until after the plugin's destroy returned.
struct aura_host_context {
  aura_host_context(aura::plugin::HostServices& s, std::string n, nlohmann::json c, const nlohmann::json& schema)
      : services(s), instance(std::move(n)), config(std::move(c)), values{config, schema, s} {}

  aura::plugin::HostServices& services;
  const std::string instance;
  const nlohmann::json config;           // as given to create (get_* read it)
  const aura::plugin::ValueSource values;  // the config, the plugin's schema, the services
  std::atomic<bool> stopped{false};
  std::atomic<bool> refusal_logged{false};
  std::atomic<std::uint64_t> accepted{0};
  std::atomic<std::uint64_t> refused_after_stop{0};
  std::atomic<std::uint64_t> invalid{0};
};

namespace aura::plugin {
namespace {

std::string copy(aura_string_view v) { return v.data ? std::string(v.data, v.size) : std::string(); }
std::string_view borrow(aura_string_view v) { return v.data ? std::string_view(v.data, v.size) : std::string_view(); }

// Where `v` holds a NUL byte, if it does. JSON text never contains one, and nlohmann's
// parser takes the first NUL for the end of the input: a view "{...}\0rest" would parse as
// its head, cut silently. Such a view is refused whole instead.
std::optional<std::size_t> nul_at(aura_string_view v) {
  if (!v.data || v.size == 0) return std::nullopt;
  const void* at = std::memchr(v.data, '\0', v.size);
  if (!at) return std::nullopt;
  return static_cast<std::size_t>(static_cast<const char*>(at) - v.data);
}

// ------------------------------------------------------------ host services (C side) -
// Every function is noexcept: nothing unwinds into a plugin.

void host_log(aura_host_context* ctx, aura_log_level level, aura_string_view message) noexcept {
  if (!ctx) return;
  try {
    ctx->services.log(ctx->instance, level, printable_text(borrow(message)));
  } catch (...) {
  }
}

std::int64_t host_now_ns(aura_host_context* ctx) noexcept {
  if (!ctx) return 0;
  try {
    return ctx->services.now_ns();
  } catch (...) {
    return 0;
  }
}

aura_status host_emit_evidence(aura_host_context* ctx, aura_string_view patch_json) noexcept {
  if (!ctx) return AURA_INVALID_ARGUMENT;
  try {
    if (ctx->stopped.load()) {
      ctx->refused_after_stop.fetch_add(1);
      if (!ctx->refusal_logged.exchange(true)) {
        spdlog::warn("instance \"{}\" emitted evidence after its stop returned; refused with AURA_STOPPED "
                     "(further refusals are counted, not logged)",
                     ctx->instance);
      }
      return AURA_STOPPED;
    }
    if (const auto nul = nul_at(patch_json)) {
      ctx->invalid.fetch_add(1);
      spdlog::warn("instance \"{}\" emitted evidence with a NUL byte at offset {} of {} (a string view's size must "
                   "not count a terminator); refused with AURA_INVALID_ARGUMENT",
                   ctx->instance, *nul, patch_json.size);
      return AURA_INVALID_ARGUMENT;
    }
    nlohmann::json patch = nlohmann::json::parse(borrow(patch_json), nullptr, /*allow_exceptions=*/false);
    if (!patch.is_object()) {
      ctx->invalid.fetch_add(1);
      spdlog::warn("instance \"{}\" emitted evidence that is not a JSON object; refused", ctx->instance);
      return AURA_INVALID_ARGUMENT;
    }
    const aura_status s = ctx->services.emit_evidence(ctx->instance, std::move(patch));
    if (s == AURA_OK) ctx->accepted.fetch_add(1);
    return s;
  } catch (...) {
    return AURA_ERROR;
  }
}

aura_status serve_text(const std::string& text, aura_string_callback callback, void* user) {
  callback(user, aura_string_view{text.data(), text.size()});
  return AURA_OK;
}

aura_status host_read_world(aura_host_context* ctx, aura_string_callback callback, void* user) noexcept {
  if (!ctx || !callback) return AURA_INVALID_ARGUMENT;
  try {
    return serve_text(ctx->services.read_world(), callback, user);
  } catch (...) {
    return AURA_ERROR;
  }
}

aura_status host_read_task(aura_host_context* ctx, aura_string_callback callback, void* user) noexcept {
  if (!ctx || !callback) return AURA_INVALID_ARGUMENT;
  try {
    return serve_text(ctx->services.read_task(), callback, user);
  } catch (...) {
    return AURA_ERROR;
  }
}

aura_status host_model_chat(aura_host_context* ctx, aura_string_view request_json, aura_string_callback callback,
                            void* user) noexcept {
  if (!ctx || !callback) return AURA_INVALID_ARGUMENT;
  try {
    if (const auto nul = nul_at(request_json)) {
      spdlog::warn("instance \"{}\" sent a model request with a NUL byte at offset {}; refused with "
                   "AURA_INVALID_ARGUMENT",
                   ctx->instance, *nul);
      return AURA_INVALID_ARGUMENT;
    }
    std::string response;
    const aura_status s = ctx->services.model_chat(ctx->instance, borrow(request_json), response);
    if (s != AURA_OK) return s;
    return serve_text(response, callback, user);
  } catch (...) {
    return AURA_ERROR;
  }
}

void host_run_finished(aura_host_context* ctx, std::uint64_t run, std::int32_t state,
                       aura_string_view message) noexcept {
  if (!ctx) return;
  try {
    ctx->services.run_finished(ctx->instance, run, state, printable_text(borrow(message)));
  } catch (...) {
  }
}

aura_status host_read_run(aura_host_context* ctx, aura_string_callback callback, void* user) noexcept {
  if (!ctx || !callback) return AURA_INVALID_ARGUMENT;
  try {
    return serve_text(ctx->services.read_run(), callback, user);
  } catch (...) {
    return AURA_ERROR;
  }
}

aura_status host_get_string(aura_host_context* ctx, aura_document document, const char* pointer, char* buffer,
                            std::size_t capacity, std::size_t* length) noexcept {
  return ctx ? get_string(ctx->values, document, pointer, buffer, capacity, length) : AURA_INVALID_ARGUMENT;
}

aura_status host_get_number(aura_host_context* ctx, aura_document document, const char* pointer, double* out) noexcept {
  return ctx ? get_number(ctx->values, document, pointer, out) : AURA_INVALID_ARGUMENT;
}

aura_status host_get_bool(aura_host_context* ctx, aura_document document, const char* pointer,
                          std::int32_t* out) noexcept {
  return ctx ? get_bool(ctx->values, document, pointer, out) : AURA_INVALID_ARGUMENT;
}

// The host table as a host of `minor` has it: struct_size ends after that minor's fields.
aura_host_api host_api_for(std::uint32_t minor) {
  aura_host_api api = host_api();
  api.abi_minor = minor;
  if (minor < 1) api.struct_size = offsetof(aura_host_api, read_run);
  else if (minor < 4) api.struct_size = offsetof(aura_host_api, get_string);
  return api;
}

std::string label(const std::string& instance, const PluginInfo& info) {
  return "instance \"" + instance + "\" (plugin \"" + info.name + "\")";
}

}  // namespace

const aura_host_api& host_api() {
  static const aura_host_api api{sizeof(aura_host_api), AURA_ABI_VERSION_MAJOR, AURA_ABI_VERSION_MINOR,
                                 &host_log,          &host_now_ns,           &host_emit_evidence,
                                 &host_read_world,   &host_read_task,        &host_model_chat,
                                 &host_run_finished, &host_read_run,
                                 &host_get_string,   &host_get_number,       &host_get_bool};
  return api;
}

std::vector<Diagnostic> validate_config(const LoadedPlugin& plugin, const nlohmann::json& config,
                                        const std::string& file, const std::string& pointer) {
  std::vector<Diagnostic> out;
  for (const auto& e : plugin.config_schema().validate(config)) {
    out.push_back(Diagnostic{file, pointer + "/config" + e.pointer, 0, 0, e.message});
  }
  return out;
}

// ------------------------------------------------------------ Instance ---------------

Instance::Instance(std::shared_ptr<const LoadedPlugin> plugin, Kind expected, std::string name,
                   const nlohmann::json& config, HostServices& services)
    : plugin_(std::move(plugin)), name_(std::move(name)) {
  const PluginInfo& info = plugin_->info();
  if (info.kind != expected) {
    throw PluginError(ErrorCode::wrong_kind, label(name_, info) + ": the plugin is a " + to_string(info.kind) +
                                                 ", but it is used as a " + to_string(expected));
  }
  context_ = std::make_unique<aura_host_context>(services, name_, config, info.config_schema);
  host_api_ = host_api_for(plugin_->host_abi().minor);
  const std::string text = config.dump();
  const aura_plugin_descriptor& d = plugin_->descriptor();
  const aura_string_view config_view{text.data(), text.size()};
  aura_instance* out = nullptr;
  aura_status status = AURA_ERROR;
  std::string reason;
  try {
    if (d.create_with_error) {  // 1.4: the reason comes through the callback, no thread-local storage
      status = d.create_with_error(
          &host_api_, context_.get(), config_view, &out,
          [](void* user, aura_string_view why) { *static_cast<std::string*>(user) = copy(why); }, &reason);
    } else {
      status = d.create(&host_api_, context_.get(), config_view, &out);
      if (status != AURA_OK || out == nullptr) reason = copy(d.last_error(nullptr));
    }
  } catch (...) {
    throw PluginError(ErrorCode::create_failed,
                      label(name_, info) + ": create threw a C++ exception across the C ABI");
  }
  if (status == AURA_OK && out == nullptr) {
    throw PluginError(ErrorCode::create_failed, label(name_, info) + ": create returned AURA_OK but no instance");
  }
  if (status != AURA_OK) {
    throw PluginError(ErrorCode::create_failed, label(name_, info) + ": create failed with " + status_name(status) +
                                                    ": " + (reason.empty() ? "(the plugin gave no reason)" : reason));
  }
  self_ = out;
}

Instance::~Instance() {
  std::lock_guard lock(mutex_);
  context_->stopped.store(true);
  try {
    plugin_->descriptor().destroy(self_);
  } catch (...) {
    spdlog::error("{}: destroy threw a C++ exception across the C ABI", label(name_, plugin_->info()));
  }
}

bool Instance::interrupt_if_busy(std::chrono::milliseconds grace, const std::string& why) {
  if (!plugin_->isolated()) return false;
  std::unique_lock lock(mutex_, std::defer_lock);
  if (lock.try_lock_for(grace)) return false;
  return kill_isolated_runner(self_, why);
}

EmitCounters Instance::emit_counters() const {
  return EmitCounters{context_->accepted.load(), context_->refused_after_stop.load(), context_->invalid.load()};
}

void Instance::set_stopped(bool stopped) {
  context_->stopped.store(stopped);
  if (!stopped) context_->refusal_logged.store(false);
}

void Instance::fail(const char* what, aura_status status) {
  const std::string reason = copy(plugin_->descriptor().last_error(self_));
  throw PluginCallError(status, label(name_, plugin_->info()) + ": " + what + " failed with " + status_name(status) +
                                    ": " + (reason.empty() ? "(the plugin gave no reason)" : reason));
}

template <class Fn>
void Instance::call(const char* what, Fn&& fn) {
  std::lock_guard lock(mutex_);
  aura_status status = AURA_ERROR;
  try {
    status = fn(self_);
  } catch (...) {
    throw PluginCallError(AURA_ERROR,
                          label(name_, plugin_->info()) + ": " + what + " threw a C++ exception across the C ABI");
  }
  if (status != AURA_OK) fail(what, status);
}

template <class Fn>
aura_status Instance::call_noexcept(const char* what, Fn&& fn) noexcept {
  try {
    call(what, std::forward<Fn>(fn));
    return AURA_OK;
  } catch (const PluginCallError& e) {
    spdlog::error("{}", e.what());
    return e.status();
  } catch (...) {
    return AURA_ERROR;
  }
}

// ------------------------------------------------------------ MonitorInstance --------

MonitorInstance::MonitorInstance(std::shared_ptr<const LoadedPlugin> plugin, std::string name,
                                 const nlohmann::json& config, HostServices& services)
    : Instance(std::move(plugin), Kind::monitor, std::move(name), config, services) {}

MonitorInstance::~MonitorInstance() {
  if (running_) {
    const auto& api = library().monitor();
    call_noexcept("stop", [&](aura_instance* self) { return api.stop(self); });
  }
}

void MonitorInstance::start() {
  const auto& api = library().monitor();
  set_stopped(false);
  call("start", [&](aura_instance* self) { return api.start(self); });
  running_ = true;
}

void MonitorInstance::stop() {
  const auto& api = library().monitor();
  running_ = false;
  try {
    call("stop", [&](aura_instance* self) { return api.stop(self); });
  } catch (...) {
    set_stopped(true);  // a failed stop still ends the monitor's right to emit
    throw;
  }
  set_stopped(true);
}

void MonitorInstance::on_frame(const FrameView& f) {
  const auto& api = library().monitor();
  aura_frame frame{};
  frame.struct_size = sizeof(aura_frame);
  frame.width = f.width;
  frame.height = f.height;
  frame.stride = f.stride;
  frame.pixel_format = f.pixel_format;
  frame.timestamp_ns = f.timestamp_ns;
  frame.sequence = f.sequence;
  frame.stream = aura_string_view{f.stream.data(), f.stream.size()};
  frame.data = f.data;
  call("on_frame", [&](aura_instance* self) { return api.on_frame(self, &frame); });
}

bool MonitorInstance::on_event(std::string_view event_json) {
  const auto& api = library().monitor();
  if (!api.on_event) return false;
  call("on_event", [&](aura_instance* self) {
    return api.on_event(self, aura_string_view{event_json.data(), event_json.size()});
  });
  return true;
}

std::optional<nlohmann::json> MonitorInstance::capabilities() {
  const auto& api = library().monitor();
  if (!api.capabilities) return std::nullopt;
  std::string text;
  call("capabilities", [&](aura_instance* self) {
    const aura_string_view v = api.capabilities(self);
    if (!v.data && !copy(library().descriptor().last_error(self)).empty()) return AURA_ERROR;
    text = copy(v);
    return AURA_OK;
  });
  if (text.empty()) return std::nullopt;
  nlohmann::json parsed = nlohmann::json::parse(text, nullptr, false);
  if (!parsed.is_object()) {
    throw PluginCallError(AURA_ERROR, label(name(), plugin()) + ": capabilities returned " +
                                          (parsed.is_discarded() ? "invalid JSON" : "JSON that is not an object") +
                                          ": " + text);
  }
  return parsed;
}

// ------------------------------------------------------------ SkillExecutorInstance --

SkillExecutorInstance::SkillExecutorInstance(std::shared_ptr<const LoadedPlugin> plugin, std::string name,
                                             const nlohmann::json& config, HostServices& services)
    : Instance(std::move(plugin), Kind::skill_executor, std::move(name), config, services) {}

nlohmann::json SkillExecutorInstance::served() {
  const auto& api = library().skill_executor();
  std::string text;
  call("served", [&](aura_instance* self) {
    const aura_string_view v = api.served(self);
    if (!v.data) return AURA_ERROR;
    text = copy(v);
    return AURA_OK;
  });
  nlohmann::json parsed = nlohmann::json::parse(text, nullptr, false);
  if (!parsed.is_object()) {
    throw PluginCallError(AURA_ERROR, label(name(), plugin()) + ": served returned " +
                                          (parsed.is_discarded() ? "invalid JSON" : "JSON that is not an object") +
                                          ": " + text);
  }
  return parsed;
}

std::uint64_t SkillExecutorInstance::start(std::string_view invocation_json) {
  const auto& api = library().skill_executor();
  std::uint64_t run = 0;
  call("start", [&](aura_instance* self) {
    return api.start(self, aura_string_view{invocation_json.data(), invocation_json.size()}, &run);
  });
  if (run == 0) throw PluginCallError(AURA_ERROR, label(name(), plugin()) + ": start returned AURA_OK but run id 0");
  return run;
}

RunStatus SkillExecutorInstance::status(std::uint64_t run) {
  const auto& api = library().skill_executor();
  RunStatus out;
  call("status", [&](aura_instance* self) {
    aura_run_status s{};
    s.struct_size = sizeof(aura_run_status);
    const aura_status st = api.status(self, run, &s);
    if (st == AURA_OK) {
      out.state = s.state;
      out.progress = s.progress;
      out.message = copy(s.message);
    }
    return st;
  });
  return out;
}

void SkillExecutorInstance::cancel(std::uint64_t run) {
  const auto& api = library().skill_executor();
  call("cancel", [&](aura_instance* self) { return api.cancel(self, run); });
}

bool SkillExecutorInstance::supports_maintain() const {
  const auto& api = library().skill_executor();
  return AURA_HAS_FIELD(&api, aura_skill_executor_api, maintain) && api.maintain != nullptr;
}

std::optional<nlohmann::json> SkillExecutorInstance::maintain(const nlohmann::json& request) {
  if (!supports_maintain()) return std::nullopt;
  const auto& api = library().skill_executor();
  const std::string text = request.dump();
  std::string answer;
  call("maintain", [&](aura_instance* self) {
    return api.maintain(self, aura_string_view{text.data(), text.size()},
                        [](void* user, aura_string_view v) { *static_cast<std::string*>(user) = copy(v); }, &answer);
  });
  nlohmann::json parsed = nlohmann::json::parse(answer, nullptr, false);
  if (!parsed.is_object()) {
    throw PluginCallError(AURA_ERROR, label(name(), plugin()) + ": maintain answered " +
                                          (parsed.is_discarded() ? "invalid JSON" : "JSON that is not an object") +
                                          ": " + answer);
  }
  return parsed;
}

// ------------------------------------------------------------ DecisionEngineInstance -

DecisionEngineInstance::DecisionEngineInstance(std::shared_ptr<const LoadedPlugin> plugin, std::string name,
                                               const nlohmann::json& config, HostServices& services)
    : Instance(std::move(plugin), Kind::decision_engine, std::move(name), config, services) {}

std::string DecisionEngineInstance::decide(std::string_view world_json) {
  const auto& api = library().decision_engine();
  std::string decision;
  std::optional<std::size_t> nul;
  call("decide", [&](aura_instance* self) {
    aura_string_view out{nullptr, 0};
    const aura_status st = api.decide(self, aura_string_view{world_json.data(), world_json.size()}, &out);
    if (st == AURA_OK && !(nul = nul_at(out))) decision = copy(out);
    return st;
  });
  if (nul)
    throw PluginCallError(AURA_INVALID_ARGUMENT, label(name(), plugin()) + ": decide answered a string with a NUL byte "
                                                 "at offset " + std::to_string(*nul) + ", expected JSON text");
  return decision;
}

void DecisionEngineInstance::reset() {
  const auto& api = library().decision_engine();
  call("reset", [&](aura_instance* self) { return api.reset(self); });
}

bool DecisionEngineInstance::supports_describe() const {
  const auto& api = library().decision_engine();
  return AURA_HAS_FIELD(&api, aura_decision_engine_api, describe) && api.describe != nullptr;
}

std::optional<std::string> DecisionEngineInstance::describe(std::string_view format) {
  if (!supports_describe()) return std::nullopt;
  const auto& api = library().decision_engine();
  std::string text;
  call("describe", [&](aura_instance* self) {
    return api.describe(self, aura_string_view{format.data(), format.size()},
                        [](void* user, aura_string_view v) { *static_cast<std::string*>(user) = copy(v); }, &text);
  });
  return text;
}

}  // namespace aura::plugin
