// aura/plugin.hpp -- header-only C++ layer over aura/plugin.h.
//
// Derive from aura::sdk::Monitor, aura::sdk::SkillExecutor or aura::sdk::DecisionEngine,
// give the class a constructor `(aura::sdk::Host host, std::string_view config_json)` and
// four static members:
//
//     static constexpr const char* kName = "my_monitor";
//     static constexpr const char* kVersion = "1.0.0";
//     static constexpr const char* kDescription = "what it does, in one line";
//     static constexpr const char* kConfigSchema = R"({"type": "object"})";
//
// then write `AURA_PLUGIN(MyClass)` once in one source file. The macro generates the C
// entry point and trampolines; every exception thrown by the class is caught at the
// boundary, turned into a status code, and its what() is served through last_error.
// Only the standard library is used, so plugins pick their own JSON library.
//
// The descriptor states the lowest ABI minor the class needs (not the SDK's): 0, or 3
// when an executor overrides maintain, 4 when an engine overrides describe. A class that
// needs a newer host for another reason (a capability key a host learnt in a later minor,
// such as 1.2's "typed_input") says so with `static constexpr std::uint32_t kAbiMinor = 2;`.
#ifndef AURA_PLUGIN_HPP
#define AURA_PLUGIN_HPP

#include <aura/plugin.h>

#include <cstdint>
#include <exception>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>

namespace aura::sdk {

inline std::string_view view(aura_string_view s) { return {s.data ? s.data : "", s.size}; }
inline aura_string_view view(std::string_view s) { return {s.data(), s.size()}; }

// Thrown by a plugin to return a specific status; any other exception maps to AURA_ERROR.
class Error : public std::runtime_error {
 public:
  Error(aura_status status, const std::string& message)
      : std::runtime_error(message), status_(status) {}
  aura_status status() const { return status_; }

 private:
  aura_status status_;
};

// The name of a status code, for messages ("AURA_STOPPED").
inline const char* status_name(aura_status status) {
  switch (status) {
    case AURA_OK: return "AURA_OK";
    case AURA_ERROR: return "AURA_ERROR";
    case AURA_INVALID_ARGUMENT: return "AURA_INVALID_ARGUMENT";
    case AURA_NOT_SUPPORTED: return "AURA_NOT_SUPPORTED";
    case AURA_NOT_FOUND: return "AURA_NOT_FOUND";
    case AURA_BUSY: return "AURA_BUSY";
    case AURA_STOPPED: return "AURA_STOPPED";
    default: return "an unknown status";
  }
}

// Throws Error(status, "<what> failed with <status>") unless `status` is AURA_OK: how a
// call the host made (on_frame, on_event, ...) passes a refused host service on, e.g.
//   aura::sdk::check(host().emit_evidence(patch), "emit_evidence");
inline void check(aura_status status, std::string_view what) {
  if (status != AURA_OK) throw Error(status, std::string(what) + " failed with " + status_name(status));
}

// The host services for one instance. Cheap to copy; valid until the instance is destroyed.
class Host {
 public:
  Host(const aura_host_api* api, aura_host_context* ctx) : api_(api), ctx_(ctx) {}

  void log(aura_log_level level, std::string_view message) const {
    if (api_->log) api_->log(ctx_, level, view(message));
  }
  void info(std::string_view m) const { log(AURA_LOG_INFO, m); }
  void warn(std::string_view m) const { log(AURA_LOG_WARN, m); }
  void error(std::string_view m) const { log(AURA_LOG_ERROR, m); }

  // The host clock; throws Error(AURA_NOT_SUPPORTED) for a host table without it (a time
  // of 0 would silently date every output to the start).
  std::int64_t now_ns() const {
    if (!api_->now_ns) throw Error(AURA_NOT_SUPPORTED, "host does not offer now_ns");
    return api_->now_ns(ctx_);
  }

  // Queues a world-model patch; returns the host's status (AURA_STOPPED after stop,
  // AURA_INVALID_ARGUMENT for a patch that is not a JSON object). Handle it: pass it on
  // with check() inside a host call, log it on the plugin's own threads.
  [[nodiscard]] aura_status emit_evidence(std::string_view patch_json) const {
    return api_->emit_evidence ? api_->emit_evidence(ctx_, view(patch_json)) : AURA_NOT_SUPPORTED;
  }

  std::string read_world() const { return read(api_->read_world, "read_world"); }
  std::string read_task() const { return read(api_->read_task, "read_task"); }

  // What the run is made of (JSON, see aura_host_api::read_run), or nullopt when the host
  // predates ABI 1.1 and does not say (its table ends before read_run).
  std::optional<std::string> read_run() const {
    if (!AURA_HAS_FIELD(api_, aura_host_api, read_run) || !api_->read_run) return std::nullopt;
    return read(api_->read_run, "read_run");
  }

  // Chat completion through the host's model service; throws Error on any failure.
  std::string model_chat(std::string_view request_json) const {
    if (!api_->model_chat) throw Error(AURA_NOT_SUPPORTED, "host has no model service");
    std::string out;
    const aura_status s = api_->model_chat(ctx_, view(request_json), &append, &out);
    if (s != AURA_OK) throw Error(s, "model_chat failed with status " + std::to_string(s));
    return out;
  }

  void run_finished(std::uint64_t run, aura_run_state state, std::string_view message) const {
    if (api_->run_finished) api_->run_finished(ctx_, run, state, view(message));
  }

  const aura_host_api* api() const { return api_; }
  aura_host_context* context() const { return ctx_; }

 private:
  using Reader = aura_status (*)(aura_host_context*, aura_string_callback, void*);
  static void append(void* user, aura_string_view text) {
    static_cast<std::string*>(user)->append(text.data ? text.data : "", text.size);
  }
  std::string read(Reader fn, const char* what) const {
    if (!fn) throw Error(AURA_NOT_SUPPORTED, std::string("host does not offer ") + what);
    std::string out;
    const aura_status s = fn(ctx_, &append, &out);
    if (s != AURA_OK) throw Error(s, std::string(what) + " failed with status " + std::to_string(s));
    return out;
  }

  const aura_host_api* api_;
  aura_host_context* ctx_;
};

// A frame as the C++ layer sees it: a view of borrowed pixels, valid during on_frame only.
struct Frame {
  std::uint32_t width, height, stride;
  aura_pixel_format pixel_format;
  std::int64_t timestamp_ns;
  std::uint64_t sequence;
  std::string_view stream;
  const std::uint8_t* data;
};

class PluginBase {
 public:
  explicit PluginBase(Host host) : host_(host) {}
  virtual ~PluginBase() = default;
  PluginBase(const PluginBase&) = delete;
  PluginBase& operator=(const PluginBase&) = delete;
  const Host& host() const { return host_; }

 private:
  Host host_;
};

class Monitor : public PluginBase {
 public:
  static constexpr aura_plugin_kind kKind = AURA_KIND_MONITOR;
  using PluginBase::PluginBase;
  virtual void start() {}
  virtual void stop() {}
  virtual void on_frame(const Frame& frame) = 0;
  virtual void on_event(std::string_view /*event_json*/) {}
  // Scheduling needs as JSON (see aura_monitor_api::capabilities); empty = defaults. A
  // throw is reported to the host as a failure (the monitor is refused), never as defaults.
  virtual std::string capabilities() const { return {}; }
};

struct RunStatus {
  aura_run_state state = AURA_RUN_RUNNING;
  double progress = 0.0;
  std::string message;
};

class SkillExecutor : public PluginBase {
 public:
  static constexpr aura_plugin_kind kKind = AURA_KIND_SKILL_EXECUTOR;
  using PluginBase::PluginBase;
  virtual std::string served() const = 0;
  virtual std::uint64_t start(std::string_view invocation_json) = 0;
  virtual RunStatus status(std::uint64_t run) = 0;
  virtual void cancel(std::uint64_t run) = 0;
  // A maintenance request (aura_skill_executor_api::maintain, ABI 1.3): returns the answer
  // JSON; throw Error(AURA_BUSY / AURA_ERROR, reason) to refuse. Not overriding it leaves
  // the table's maintain NULL (the host says "not supported") and the plugin declares ABI
  // 1.2, so it still loads on 1.2 hosts.
  virtual std::string maintain(std::string_view /*request_json*/) {
    throw Error(AURA_NOT_SUPPORTED, "this skill executor offers no maintenance requests");
  }
};

class DecisionEngine : public PluginBase {
 public:
  static constexpr aura_plugin_kind kKind = AURA_KIND_DECISION_ENGINE;
  using PluginBase::PluginBase;
  virtual std::string decide(std::string_view world_json) = 0;
  virtual void reset() {}
  // A description for people (aura_decision_engine_api::describe, ABI 1.4) in `format`
  // ("text", "dot"); throw Error(AURA_NOT_SUPPORTED, ...) for a format it does not offer.
  // Not overriding it leaves the table's describe NULL and needs no 1.4 host.
  virtual std::string describe(std::string_view /*format*/) {
    throw Error(AURA_NOT_SUPPORTED, "this decision engine does not describe itself");
  }
};

namespace detail {

// What the C side holds: the user's object plus buffers for strings handed back.
template <class T>
struct Instance {
  std::unique_ptr<T> object;
  std::string last_error;
  std::string out;  // served / capabilities / decision / status message
};

// The plugin's side of negotiation: it serves hosts of its own major. (A host older than
// the plugin's minor refuses the plugin itself, seeing the descriptor's abi_minor.)
constexpr bool host_is_compatible(std::uint32_t major, std::uint32_t /*minor*/) {
  return major == AURA_ABI_VERSION_MAJOR;
}

// Whether T overrides SkillExecutor::maintain (then &T::maintain is a member of T).
template <class T>
constexpr bool overrides_maintain() {
  if constexpr (std::is_base_of_v<SkillExecutor, T>)
    return !std::is_same_v<decltype(&T::maintain), std::string (SkillExecutor::*)(std::string_view)>;
  else
    return false;
}

// Whether T overrides DecisionEngine::describe.
template <class T>
constexpr bool overrides_describe() {
  if constexpr (std::is_base_of_v<DecisionEngine, T>)
    return !std::is_same_v<decltype(&T::describe), std::string (DecisionEngine::*)(std::string_view)>;
  else
    return false;
}

// T::kAbiMinor when T states one, else 0.
template <class T, class = void>
struct stated_minor : std::integral_constant<std::uint32_t, 0> {};
template <class T>
struct stated_minor<T, std::void_t<decltype(T::kAbiMinor)>> : std::integral_constant<std::uint32_t, T::kAbiMinor> {};

// The minor the descriptor requires: the lowest whose additions T uses, so that a plugin
// built with a newer SDK keeps loading on older hosts. 4 for an engine that overrides
// describe, 3 for an executor that overrides maintain, else 0; or T::kAbiMinor if higher.
// (Host::read_run checks its host's table, so using it needs no 1.1 host.)
template <class T>
constexpr std::uint32_t declared_minor() {
  const std::uint32_t used = overrides_describe<T>() ? 4 : overrides_maintain<T>() ? 3 : 0;
  return stated_minor<T>::value > used ? stated_minor<T>::value : used;
}

// The reason of the last failed create on this thread, for hosts before 1.4 (which read
// it with last_error(NULL)); 1.4 hosts get it through create_with_error's callback.
inline std::string& create_error() {
  thread_local std::string message;
  return message;
}

// An exception's reason, never empty: an empty last_error would read as "no reason".
inline std::string reason(const char* what) {
  return (what && *what) ? std::string(what) : std::string("an exception without a message");
}

template <class T, class F>
aura_status guarded(aura_instance* self, F&& f) noexcept {
  auto* inst = reinterpret_cast<Instance<T>*>(self);
  if (!inst) return AURA_INVALID_ARGUMENT;
  try {
    f(*inst);
    return AURA_OK;
  } catch (const Error& e) {
    inst->last_error = reason(e.what());
    return e.status();
  } catch (const std::exception& e) {
    inst->last_error = reason(e.what());
    return AURA_ERROR;
  } catch (...) {
    inst->last_error = "unknown exception";
    return AURA_ERROR;
  }
}

template <class T>
struct Glue {
  // Creates the object; on failure stores the reason in `why`.
  static aura_status make(const aura_host_api* host, aura_host_context* ctx, aura_string_view config,
                          aura_instance** out, std::string& why) noexcept {
    if (out) *out = nullptr;
    if (!host || !out) {
      why = "create: host or out is NULL";
      return AURA_INVALID_ARGUMENT;
    }
    try {
      auto inst = std::make_unique<Instance<T>>();
      inst->object = std::make_unique<T>(Host(host, ctx), view(config));
      *out = reinterpret_cast<aura_instance*>(inst.release());
      return AURA_OK;
    } catch (const Error& e) {
      why = reason(e.what());
      return e.status();
    } catch (const std::exception& e) {
      why = reason(e.what());
      return AURA_ERROR;
    } catch (...) {
      why = "unknown exception";
      return AURA_ERROR;
    }
  }
  static aura_status create(const aura_host_api* host, aura_host_context* ctx,
                            aura_string_view config, aura_instance** out) noexcept {
    return make(host, ctx, config, out, create_error());
  }
  static aura_status create_with_error(const aura_host_api* host, aura_host_context* ctx, aura_string_view config,
                                       aura_instance** out, aura_string_callback on_error, void* user) noexcept {
    std::string why;
    const aura_status status = make(host, ctx, config, out, why);
    if (status != AURA_OK && on_error) on_error(user, view(std::string_view(why)));
    return status;
  }
  static void destroy(aura_instance* self) noexcept {
    try {
      delete reinterpret_cast<Instance<T>*>(self);
    } catch (...) {
    }
  }
  static aura_string_view last_error(aura_instance* self) noexcept {
    if (!self) return view(std::string_view(create_error()));
    return view(std::string_view(reinterpret_cast<Instance<T>*>(self)->last_error));
  }

  // Monitor
  static aura_status start(aura_instance* s) noexcept {
    return guarded<T>(s, [](Instance<T>& i) { i.object->start(); });
  }
  static aura_status stop(aura_instance* s) noexcept {
    return guarded<T>(s, [](Instance<T>& i) { i.object->stop(); });
  }
  static aura_status on_frame(aura_instance* s, const aura_frame* f) noexcept {
    if (!f) return AURA_INVALID_ARGUMENT;
    return guarded<T>(s, [f](Instance<T>& i) {
      i.object->on_frame(Frame{f->width, f->height, f->stride, f->pixel_format,
                               f->timestamp_ns, f->sequence, view(f->stream), f->data});
    });
  }
  static aura_status on_event(aura_instance* s, aura_string_view e) noexcept {
    return guarded<T>(s, [e](Instance<T>& i) { i.object->on_event(view(e)); });
  }
  static aura_string_view capabilities(aura_instance* s) noexcept {
    auto* inst = reinterpret_cast<Instance<T>*>(s);
    if (guarded<T>(s, [](Instance<T>& i) { i.out = i.object->capabilities(); }) != AURA_OK)
      return {nullptr, 0};
    return view(std::string_view(inst->out));
  }

  // Skill executor
  static aura_string_view served(aura_instance* s) noexcept {
    auto* inst = reinterpret_cast<Instance<T>*>(s);
    if (guarded<T>(s, [](Instance<T>& i) { i.out = i.object->served(); }) != AURA_OK)
      return {nullptr, 0};
    return view(std::string_view(inst->out));
  }
  static aura_status start_run(aura_instance* s, aura_string_view inv, std::uint64_t* run) noexcept {
    if (!run) return AURA_INVALID_ARGUMENT;
    return guarded<T>(s, [inv, run](Instance<T>& i) { *run = i.object->start(view(inv)); });
  }
  static aura_status status(aura_instance* s, std::uint64_t run, aura_run_status* out) noexcept {
    if (!out) return AURA_INVALID_ARGUMENT;
    return guarded<T>(s, [run, out](Instance<T>& i) {
      RunStatus st = i.object->status(run);
      i.out = std::move(st.message);
      out->state = st.state;
      if (AURA_HAS_FIELD(out, aura_run_status, progress)) out->progress = st.progress;
      if (AURA_HAS_FIELD(out, aura_run_status, message)) out->message = view(std::string_view(i.out));
    });
  }
  static aura_status cancel(aura_instance* s, std::uint64_t run) noexcept {
    return guarded<T>(s, [run](Instance<T>& i) { i.object->cancel(run); });
  }
  static aura_status maintain(aura_instance* s, aura_string_view request, aura_string_callback callback,
                              void* user) noexcept {
    if (!callback) return AURA_INVALID_ARGUMENT;
    return guarded<T>(s, [request, callback, user](Instance<T>& i) {
      i.out = i.object->maintain(view(request));
      callback(user, view(std::string_view(i.out)));
    });
  }

  // Decision engine
  static aura_status decide(aura_instance* s, aura_string_view world, aura_string_view* out) noexcept {
    if (!out) return AURA_INVALID_ARGUMENT;
    return guarded<T>(s, [world, out](Instance<T>& i) {
      i.out = i.object->decide(view(world));
      *out = view(std::string_view(i.out));
    });
  }
  static aura_status reset(aura_instance* s) noexcept {
    return guarded<T>(s, [](Instance<T>& i) { i.object->reset(); });
  }
  static aura_status describe(aura_instance* s, aura_string_view format, aura_string_callback callback,
                              void* user) noexcept {
    if (!callback) return AURA_INVALID_ARGUMENT;
    return guarded<T>(s, [format, callback, user](Instance<T>& i) {
      i.out = i.object->describe(view(format));
      callback(user, view(std::string_view(i.out)));
    });
  }

  static const aura_plugin_descriptor* descriptor() noexcept {
    static const aura_plugin_descriptor d = make_descriptor();
    return &d;
  }

 private:
  static aura_plugin_descriptor make_descriptor() noexcept {
    aura_plugin_descriptor d{};
    d.struct_size = sizeof(aura_plugin_descriptor);
    d.abi_major = AURA_ABI_VERSION_MAJOR;
    d.abi_minor = declared_minor<T>();
    d.kind = T::kKind;
    d.name = T::kName;
    d.version = T::kVersion;
    d.description = T::kDescription;
    d.config_schema = T::kConfigSchema;
    d.create = &create;
    d.destroy = &destroy;
    d.last_error = &last_error;
    d.create_with_error = &create_with_error;
    d.sdk_abi_minor = AURA_ABI_VERSION_MINOR;
    if constexpr (std::is_base_of_v<Monitor, T>) {
      static const aura_monitor_api api{sizeof(aura_monitor_api), &start, &stop, &on_frame,
                                        &on_event, &capabilities};
      d.monitor = &api;
    } else if constexpr (std::is_base_of_v<SkillExecutor, T>) {
      static const aura_skill_executor_api api{sizeof(aura_skill_executor_api), &served, &start_run, &status,
                                               &cancel, overrides_maintain<T>() ? &maintain : nullptr};
      d.skill_executor = &api;
    } else {
      static_assert(std::is_base_of_v<DecisionEngine, T>,
                    "AURA_PLUGIN needs a Monitor, SkillExecutor or DecisionEngine");
      static const aura_decision_engine_api api{sizeof(aura_decision_engine_api), &decide, &reset,
                                                overrides_describe<T>() ? &describe : nullptr};
      d.decision_engine = &api;
    }
    return d;
  }
};

}  // namespace detail
}  // namespace aura::sdk

// Generates the plugin's C entry point for class T. Use once per shared object.
#define AURA_PLUGIN(T)                                                                       \
  extern "C" AURA_PLUGIN_EXPORT const aura_plugin_descriptor* aura_plugin_entry(             \
      std::uint32_t host_major, std::uint32_t host_minor) {                                  \
    static_assert(std::is_base_of_v<::aura::sdk::PluginBase, T>,                              \
                  "AURA_PLUGIN needs a class derived from Monitor, SkillExecutor or "         \
                  "DecisionEngine");                                                          \
    if (!::aura::sdk::detail::host_is_compatible(host_major, host_minor)) return nullptr;     \
    return ::aura::sdk::detail::Glue<T>::descriptor();                                        \
  }

#endif  // AURA_PLUGIN_HPP
