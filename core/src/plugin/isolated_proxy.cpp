// The host side of process isolation: a plugin whose C ABI tables forward every call to
// an aura-plugin-runner process (see aura/plugin/isolation.hpp).
#include "aura/plugin/isolation.hpp"

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <mutex>

#include <signal.h>

#include <spdlog/spdlog.h>

#include "aura/plugin/errors.hpp"
#include "aura/plugin/instance.hpp"
#include "aura/plugin/search_path.hpp"
#include "runner_process.hpp"

namespace aura::plugin {
namespace {

using Clock = std::chrono::steady_clock;
constexpr std::chrono::milliseconds kStartup{10000};

std::chrono::milliseconds to_ms(double s) { return std::chrono::milliseconds(static_cast<long long>(s * 1000.0)); }
std::string seconds(double s) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.2f", s);
  return buffer;
}

// One isolated instance: the plugin's aura_instance is this object, never the plugin's.
class Proxy {
 public:
  Proxy(RunnerLaunch launch, task::Isolation isolation, std::string config, const aura_host_api* host,
        aura_host_context* ctx)
      : launch_(std::move(launch)), isolation_(isolation), config_(std::move(config)), host_(host), ctx_(ctx) {}

  // Starts the first runner and creates the plugin in it; the plugin's status on failure.
  aura_status begin(std::string& why) {
    wire::Message hello;
    runner_ = RunnerProcess::start(launch_, host_, ctx_, kStartup, hello, why);
    if (!runner_) return AURA_ERROR;
    if (hello.a != AURA_OK) {
      why = hello.body;
      runner_.reset();
      return AURA_ERROR;
    }
    const aura_status s = call(wire::Op::create, 0, config_, nullptr, "create", std::max(isolation_.deadline_s, 10.0));
    if (s != AURA_OK) why = last_error_;
    return s;
  }

  // A command to the runner; a runner that is down is restarted first when it is due.
  aura_status command(wire::Op op, std::int64_t a, const std::string& body, wire::Message* answer, const char* what) {
    if (!runner_ && !restart(what)) return AURA_ERROR;
    return call(op, a, body, answer, what, isolation_.deadline_s);
  }

  aura_status on_frame(const aura_frame& f) {
    if (!runner_ && !restart("on_frame")) return AURA_ERROR;
    const std::size_t bytes = static_cast<std::size_t>(f.stride) * f.height;
    if (!runner_->write_frame(f.data, bytes)) {
      last_error_ = std::string("cannot write the frame to the runner's shared memory: ") + std::strerror(errno);
      return AURA_ERROR;
    }
    wire::FrameMeta meta{f.width, f.height, f.stride, f.pixel_format, f.timestamp_ns, f.sequence, bytes};
    std::string body(sizeof meta + f.stream.size, '\0');
    std::memcpy(body.data(), &meta, sizeof meta);
    if (f.stream.size) std::memcpy(body.data() + sizeof meta, f.stream.data, f.stream.size);
    return call(wire::Op::on_frame, 0, body, nullptr, "on_frame", isolation_.deadline_s);
  }

  bool down() const { return !runner_; }

  // From another thread, during a call: SIGKILL the runner (the call then sees it die).
  bool kill_now(const std::string& why) {
    std::lock_guard lock(state_mutex_);
    if (state_.pid <= 0) return false;
    killed_by_ = why;
    spdlog::error("isolated instance \"{}\": a stop kills its runner (pid {}) inside a call: {}", launch_.instance,
                  state_.pid, why);
    return ::kill(static_cast<pid_t>(state_.pid), SIGKILL) == 0;
  }
  void set_started(bool started) { started_ = started; }
  const std::string& last_error() const { return last_error_; }
  // What a call's answer lends the plugin's caller until the next call (plugin.h OWNERSHIP:
  // valid until the next call into the instance).
  std::string& kept_text() { return kept_; }

  IsolationState state() const {
    std::lock_guard lock(state_mutex_);
    IsolationState s = state_;
    s.gave_up = s.down && s.restarts >= isolation_.max_restarts;
    s.retry_due = s.down && !s.gave_up && Clock::now() >= next_restart_;
    return s;
  }

  // Ends the runner: destroy the plugin there (bounded by the deadline), then the process.
  void shutdown() {
    if (!runner_) return;
    wire::Message m;
    int status = 0;
    const auto outcome =
        runner_->call(wire::Op::destroy, 0, {}, Clock::now() + to_ms(isolation_.deadline_s), m, &status);
    if (outcome == RunnerProcess::Outcome::timed_out) {
      runner_->kill();
      spdlog::error("instance \"{}\": destroy did not return within {} s; its runner was killed", launch_.instance,
                    seconds(isolation_.deadline_s));
    }
    runner_.reset();
  }

 private:
  aura_status call(wire::Op op, std::int64_t a, const std::string& body, wire::Message* answer, const char* what,
                   double deadline_s) {
    wire::Message m;
    int status = 0;
    const std::int64_t pid = runner_->pid();
    switch (runner_->call(op, a, body, Clock::now() + to_ms(deadline_s), m, &status)) {
      case RunnerProcess::Outcome::answered:
        break;
      case RunnerProcess::Outcome::died: {
        std::string killer;
        {
          std::lock_guard lock(state_mutex_);
          killer.swap(killed_by_);
        }
        if (!killer.empty())
          return fault("its runner (pid " + std::to_string(pid) + ") was killed by a stop (" + killer + ") during " + what);
        return fault("its runner (pid " + std::to_string(pid) + ") " + describe_wait_status(status) + " during " + what);
      }
      case RunnerProcess::Outcome::timed_out:
        runner_->kill();
        return fault(std::string(what) + " did not return within its deadline of " + seconds(deadline_s) +
                     " s; its runner (pid " + std::to_string(pid) + ") was killed");
      case RunnerProcess::Outcome::protocol_error:
        runner_->kill();
        return fault("its runner (pid " + std::to_string(pid) + ") answered " + what +
                     " out of protocol; it was killed");
    }
    if (isolation_.memory_limit_mb) {
      const double mb = static_cast<double>(runner_->resident_bytes()) / (1024.0 * 1024.0);
      if (mb > *isolation_.memory_limit_mb) {
        runner_->kill();
        return fault("its runner (pid " + std::to_string(pid) + ") holds " + seconds(mb) + " MB after " + what +
                     ", over its memory_limit_mb of " + seconds(*isolation_.memory_limit_mb) + "; it was killed");
      }
    }
    const auto answered = static_cast<aura_status>(m.a);
    if (answered != AURA_OK) last_error_ = m.body;
    else if (answer) *answer = std::move(m);
    return answered;
  }

  aura_status fault(const std::string& reason) {
    runner_.reset();
    std::lock_guard lock(state_mutex_);
    state_.faults.push_back(reason);
    state_.down = true;
    state_.pid = 0;
    const double backoff = isolation_.restart_backoff_s * std::pow(2.0, state_.restarts);
    next_restart_ = Clock::now() + to_ms(backoff);
    const bool left = state_.restarts < isolation_.max_restarts;
    last_error_ = "isolated instance \"" + launch_.instance + "\": " + reason +
                  (left ? "; restart " + std::to_string(state_.restarts + 1) + " of " +
                              std::to_string(isolation_.max_restarts) + " in " + seconds(backoff) + " s"
                        : "; no restart left (max_restarts " + std::to_string(isolation_.max_restarts) + ")");
    spdlog::error("{}", last_error_);
    return AURA_ERROR;
  }

  // A new runner, the plugin created again with the same config (and started when it was).
  bool restart(const char* what) {
    {
      std::lock_guard lock(state_mutex_);
      const std::string last = state_.faults.empty() ? std::string("none") : state_.faults.back();
      if (state_.restarts >= isolation_.max_restarts) {
        last_error_ = "isolated instance \"" + launch_.instance + "\" is down for good after " +
                      std::to_string(state_.faults.size()) + " faults (max_restarts " +
                      std::to_string(isolation_.max_restarts) + "); the last: " + last;
        return false;
      }
      if (Clock::now() < next_restart_) {
        last_error_ = "isolated instance \"" + launch_.instance + "\" is down (" + last + "); " + what +
                      " refused until its restart is due";
        return false;
      }
      ++state_.restarts;
    }
    std::string why;
    wire::Message hello;
    runner_ = RunnerProcess::start(launch_, host_, ctx_, kStartup, hello, why);
    if (!runner_ || hello.a != AURA_OK) {
      fault("a restart failed: " + (runner_ ? hello.body : why));
      return false;
    }
    if (call(wire::Op::create, 0, config_, nullptr, "create", std::max(isolation_.deadline_s, 10.0)) != AURA_OK)
      return false;
    if (started_ && call(wire::Op::start, 0, {}, nullptr, "start", isolation_.deadline_s) != AURA_OK) return false;
    std::lock_guard lock(state_mutex_);
    state_.down = false;
    state_.pid = runner_->pid();
    spdlog::warn("isolated instance \"{}\": runner restarted (restart {} of {}, pid {}) after: {}", launch_.instance,
                 state_.restarts, isolation_.max_restarts, state_.pid, state_.faults.back());
    return true;
  }

 public:
  void init_state() {
    std::lock_guard lock(state_mutex_);
    state_.pid = runner_ ? runner_->pid() : 0;
    state_.max_restarts = isolation_.max_restarts;
    state_.deadline_s = isolation_.deadline_s;
  }

 private:
  RunnerLaunch launch_;
  task::Isolation isolation_;
  std::string config_;
  const aura_host_api* host_;
  aura_host_context* ctx_;
  std::unique_ptr<RunnerProcess> runner_;
  bool started_ = false;
  std::string last_error_;
  std::string kept_;
  mutable std::mutex state_mutex_;  // state_, next_restart_, killed_by_: used from other threads
  std::string killed_by_;           // why a stop killed the runner during the current call
  IsolationState state_;
  Clock::time_point next_restart_{};
};

Proxy& proxy(aura_instance* self) { return *reinterpret_cast<Proxy*>(self); }
aura_string_view view(const std::string& s) { return aura_string_view{s.data(), s.size()}; }
std::string text(aura_string_view v) { return v.data ? std::string(v.data, v.size) : std::string(); }

// ------------------------------------------------------------ the proxy's C ABI -----
// Every function is noexcept: nothing unwinds into the host's C glue.

task::Isolation isolation_from(const nlohmann::json& j) {
  task::Isolation iso;
  iso.process = true;
  iso.deadline_s = j.at("deadline_s").get<double>();
  iso.max_restarts = j.at("max_restarts").get<int>();
  iso.restart_backoff_s = j.at("restart_backoff_s").get<double>();
  if (j.contains("memory_limit_mb") && !j["memory_limit_mb"].is_null())
    iso.memory_limit_mb = j["memory_limit_mb"].get<double>();
  return iso;
}

aura_status proxy_create(const aura_host_api* host, aura_host_context* ctx, aura_string_view config,
                         aura_instance** out, aura_string_callback on_error, void* error_user) noexcept {
  *out = nullptr;
  try {
    const nlohmann::json wrapper = nlohmann::json::parse(text(config));
    RunnerLaunch launch{plugin_runner_path(), wrapper.at("plugin_path").get<std::string>(),
                        wrapper.at("plugin_name").get<std::string>(), wrapper.at("instance").get<std::string>()};
    auto p = std::make_unique<Proxy>(std::move(launch), isolation_from(wrapper.at("isolation")),
                                     wrapper.at("config").dump(), host, ctx);
    std::string why;
    const aura_status s = p->begin(why);
    if (s != AURA_OK) {
      on_error(error_user, view(why));
      return s;
    }
    p->init_state();
    *out = reinterpret_cast<aura_instance*>(p.release());
    return AURA_OK;
  } catch (const std::exception& e) {
    const std::string why = std::string("isolated create: ") + e.what();
    on_error(error_user, view(why));
    return AURA_ERROR;
  }
}

void proxy_destroy(aura_instance* self) noexcept {
  if (!self) return;
  try {
    proxy(self).shutdown();
  } catch (...) {
  }
  delete &proxy(self);
}

aura_string_view proxy_last_error(aura_instance* self) noexcept {
  static const std::string none;
  return view(self ? proxy(self).last_error() : none);
}

aura_status proxy_start(aura_instance* self) noexcept {
  try {
    Proxy& p = proxy(self);
    const aura_status s = p.command(wire::Op::start, 0, {}, nullptr, "start");
    if (s == AURA_OK) p.set_started(true);
    return s;
  } catch (...) {
    return AURA_ERROR;
  }
}

aura_status proxy_stop(aura_instance* self) noexcept {
  try {
    Proxy& p = proxy(self);
    p.set_started(false);
    if (p.down()) return AURA_OK;  // nothing runs that could be stopped
    return p.command(wire::Op::stop, 0, {}, nullptr, "stop");
  } catch (...) {
    return AURA_ERROR;
  }
}

aura_status proxy_on_frame(aura_instance* self, const aura_frame* frame) noexcept {
  try {
    return frame ? proxy(self).on_frame(*frame) : AURA_INVALID_ARGUMENT;
  } catch (...) {
    return AURA_ERROR;
  }
}

aura_status proxy_on_event(aura_instance* self, aura_string_view event_json) noexcept {
  try {
    Proxy& p = proxy(self);
    if (p.down()) return AURA_OK;  // the plugin's next process starts afresh; the event is not for it
    return p.command(wire::Op::on_event, 0, text(event_json), nullptr, "on_event");
  } catch (...) {
    return AURA_ERROR;
  }
}

// A command whose answer's body is lent to the caller (kept until the next call).
aura_string_view kept_answer(Proxy& p, wire::Op op, std::int64_t a, const std::string& body, const char* what) {
  wire::Message m;
  if (p.command(op, a, body, &m, what) != AURA_OK) return aura_string_view{nullptr, 0};
  p.kept_text() = std::move(m.body);
  return view(p.kept_text());
}

aura_string_view proxy_capabilities(aura_instance* self) noexcept {
  try {
    return kept_answer(proxy(self), wire::Op::capabilities, 0, {}, "capabilities");
  } catch (...) {
    return aura_string_view{nullptr, 0};
  }
}

// ---- skill executors

aura_string_view proxy_served(aura_instance* self) noexcept {
  try {
    return kept_answer(proxy(self), wire::Op::served, 0, {}, "served");
  } catch (...) {
    return aura_string_view{nullptr, 0};
  }
}

aura_status proxy_skill_start(aura_instance* self, aura_string_view invocation, std::uint64_t* out_run) noexcept {
  try {
    wire::Message m;
    const aura_status s = proxy(self).command(wire::Op::skill_start, 0, text(invocation), &m, "start");
    if (s == AURA_OK) *out_run = static_cast<std::uint64_t>(m.b);
    return s;
  } catch (...) {
    return AURA_ERROR;
  }
}

aura_status proxy_skill_status(aura_instance* self, std::uint64_t run, aura_run_status* out) noexcept {
  try {
    Proxy& p = proxy(self);
    wire::Message m;
    const aura_status s = p.command(wire::Op::skill_status, static_cast<std::int64_t>(run), {}, &m, "status");
    if (s != AURA_OK) return s;
    if (m.body.size() < sizeof(double)) return AURA_ERROR;
    double progress = 0;
    std::memcpy(&progress, m.body.data(), sizeof progress);
    p.kept_text() = m.body.substr(sizeof(double));
    out->state = static_cast<aura_run_state>(m.b);
    out->progress = progress;
    out->message = view(p.kept_text());
    return AURA_OK;
  } catch (...) {
    return AURA_ERROR;
  }
}

aura_status proxy_skill_cancel(aura_instance* self, std::uint64_t run) noexcept {
  try {
    Proxy& p = proxy(self);
    if (p.down()) return AURA_OK;  // the process that ran it is gone, and the arm stopped with it
    return p.command(wire::Op::skill_cancel, static_cast<std::int64_t>(run), {}, nullptr, "cancel");
  } catch (...) {
    return AURA_ERROR;
  }
}

aura_status proxy_maintain(aura_instance* self, aura_string_view request, aura_string_callback callback,
                           void* user) noexcept {
  try {
    wire::Message m;
    const aura_status s = proxy(self).command(wire::Op::maintain, 0, text(request), &m, "maintain");
    if (s == AURA_OK) callback(user, view(m.body));
    return s;
  } catch (...) {
    return AURA_ERROR;
  }
}

// ---- decision engines

aura_status proxy_decide(aura_instance* self, aura_string_view world, aura_string_view* out) noexcept {
  try {
    Proxy& p = proxy(self);
    wire::Message m;
    const aura_status s = p.command(wire::Op::decide, 0, text(world), &m, "decide");
    if (s != AURA_OK) return s;
    p.kept_text() = std::move(m.body);
    *out = view(p.kept_text());
    return AURA_OK;
  } catch (...) {
    return AURA_ERROR;
  }
}

aura_status proxy_reset(aura_instance* self) noexcept {
  try {
    return proxy(self).command(wire::Op::reset, 0, {}, nullptr, "reset");
  } catch (...) {
    return AURA_ERROR;
  }
}

aura_status proxy_describe(aura_instance* self, aura_string_view format, aura_string_callback callback,
                           void* user) noexcept {
  try {
    wire::Message m;
    const aura_status s = proxy(self).command(wire::Op::describe, 0, text(format), &m, "describe");
    if (s == AURA_OK) callback(user, view(m.body));
    return s;
  } catch (...) {
    return AURA_ERROR;
  }
}

// What the runner's Hello said of the plugin.
PluginInfo info_from(const nlohmann::json& j) {
  PluginInfo info;
  info.name = j.at("name").get<std::string>();
  info.version = j.at("version").get<std::string>();
  info.description = j.at("description").get<std::string>();
  switch (j.at("kind").get<int>()) {
    case AURA_KIND_MONITOR: info.kind = task::Kind::monitor; break;
    case AURA_KIND_SKILL_EXECUTOR: info.kind = task::Kind::skill_executor; break;
    case AURA_KIND_DECISION_ENGINE: info.kind = task::Kind::decision_engine; break;
    default: throw std::invalid_argument("an unknown plugin kind " + j.at("kind").dump());
  }
  info.abi_major = j.at("abi_major").get<std::uint32_t>();
  info.abi_minor = j.at("abi_minor").get<std::uint32_t>();
  info.sdk_abi_minor = j.at("sdk_abi_minor").get<std::uint32_t>();
  info.path = j.at("path").get<std::string>();
  info.config_schema = j.at("config_schema");
  return info;
}

}  // namespace

std::filesystem::path plugin_runner_path() {
  if (const char* env = std::getenv("AURA_PLUGIN_RUNNER"); env && *env) return env;
  const std::filesystem::path dir = current_executable().parent_path();
  std::error_code ec;
  if (std::filesystem::exists(dir / "aura-plugin-runner", ec)) return dir / "aura-plugin-runner";
  return dir.parent_path() / "bin" / "aura-plugin-runner";
}

std::shared_ptr<const LoadedPlugin> load_isolated_plugin(const std::filesystem::path& path,
                                                         const std::string& expected_name, Kind kind) {
  RunnerLaunch launch{plugin_runner_path(), path, expected_name, "(describe)"};
  wire::Message hello;
  std::string why;
  auto runner = RunnerProcess::start(launch, nullptr, nullptr, kStartup, hello, why);
  if (!runner) throw PluginError(ErrorCode::not_a_plugin, path.string() + ": isolation \"process\": " + why);
  if (hello.a != AURA_OK) throw PluginError(static_cast<ErrorCode>(hello.b), hello.body);
  runner.reset();
  PluginInfo info;
  try {
    info = info_from(nlohmann::json::parse(hello.body));
  } catch (const std::exception& e) {
    throw PluginError(ErrorCode::not_a_plugin, path.string() + ": the runner described the plugin out of protocol: " +
                                                   e.what());
  }
  const nlohmann::json described = nlohmann::json::parse(hello.body);
  if (info.kind != kind) {
    throw PluginError(ErrorCode::wrong_kind, "plugin \"" + info.name + "\" (" + path.string() + ") is a " +
                                                 to_string(info.kind) + ", not a " + to_string(kind));
  }
  aura::json::Schema schema = aura::json::Schema::compile(info.config_schema);
  std::shared_ptr<LoadedPlugin> plugin = LoadedPlugin::make_isolated(std::move(info), std::move(schema));
  plugin->host_abi_ = HostAbi{};
  aura_plugin_descriptor& d = plugin->descriptor_;
  switch (plugin->info_.kind) {
    case Kind::monitor: {
      aura_monitor_api& m = plugin->monitor_;
      m.struct_size = sizeof(aura_monitor_api);
      m.start = proxy_start;
      m.stop = proxy_stop;
      m.on_frame = proxy_on_frame;
      m.on_event = described.value("has_on_event", false) ? proxy_on_event : nullptr;
      m.capabilities = described.value("has_capabilities", false) ? proxy_capabilities : nullptr;
      d.kind = AURA_KIND_MONITOR;
      d.monitor = &m;
      break;
    }
    case Kind::skill_executor: {
      aura_skill_executor_api& e = plugin->skill_executor_;
      e.struct_size = sizeof(aura_skill_executor_api);
      e.served = proxy_served;
      e.start = proxy_skill_start;
      e.status = proxy_skill_status;
      e.cancel = proxy_skill_cancel;
      e.maintain = described.value("has_maintain", false) ? proxy_maintain : nullptr;
      d.kind = AURA_KIND_SKILL_EXECUTOR;
      d.skill_executor = &e;
      break;
    }
    case Kind::decision_engine: {
      aura_decision_engine_api& e = plugin->decision_engine_;
      e.struct_size = sizeof(aura_decision_engine_api);
      e.decide = proxy_decide;
      e.reset = proxy_reset;
      e.describe = described.value("has_describe", false) ? proxy_describe : nullptr;
      d.kind = AURA_KIND_DECISION_ENGINE;
      d.decision_engine = &e;
      break;
    }
  }
  d.struct_size = sizeof(aura_plugin_descriptor);
  d.abi_major = plugin->info_.abi_major;
  d.abi_minor = plugin->info_.abi_minor;
  d.name = plugin->info_.name.c_str();
  d.version = plugin->info_.version.c_str();
  d.description = plugin->info_.description.c_str();
  d.config_schema = "{}";  // the schema is the plugin's, in info().config_schema
  d.destroy = proxy_destroy;
  d.last_error = proxy_last_error;
  d.create_with_error = proxy_create;
  d.sdk_abi_minor = plugin->info_.sdk_abi_minor;
  return plugin;
}

nlohmann::json isolated_config(const LoadedPlugin& isolated, const std::string& instance,
                               const nlohmann::json& config, const task::Isolation& isolation) {
  return {{"plugin_path", isolated.info().path.string()},
          {"plugin_name", isolated.info().name},
          {"instance", instance},
          {"config", config},
          {"isolation",
           {{"deadline_s", isolation.deadline_s},
            {"max_restarts", isolation.max_restarts},
            {"restart_backoff_s", isolation.restart_backoff_s},
            {"memory_limit_mb", isolation.memory_limit_mb ? nlohmann::json(*isolation.memory_limit_mb)
                                                          : nlohmann::json()}}}};
}

IsolationState isolation_state(aura_instance* self) { return proxy(self).state(); }

bool kill_isolated_runner(aura_instance* self, const std::string& why) { return proxy(self).kill_now(why); }

std::optional<IsolationState> Instance::isolation() const {
  if (!library().isolated()) return std::nullopt;
  return isolation_state(self());
}

}  // namespace aura::plugin
