// aura-plugin-runner -- hosts one process-isolated plugin instance for aura-host
// (workflow_config "isolation": "process"; aura/plugin/isolation.hpp).
//
//   aura-plugin-runner --plugin <file.so> --name <plugin name> --instance <instance name>
//
// Started by the host with the command channel on fd 3, the service channel on fd 4 and
// the frame memfd on fd 5 (aura/plugin/isolation_protocol.hpp). It loads and negotiates
// the unmodified .so as the host would (load_plugin_library), answers a Hello describing
// it, then runs the host's commands against one instance of its kind (monitor, skill
// executor, decision engine) whose host services are
// forwarded back over the service channel. It exits when the command channel closes: at
// the host's request, or when the host is gone -- a watcher thread sees the hang-up even
// while the plugin is stuck in a call. (Not PR_SET_PDEATHSIG: it fires when the host
// *thread* that started the runner ends, and pool threads do.) Not meant to be started
// by hand.
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <memory>
#include <mutex>
#include <string>

#include <thread>

#include <fcntl.h>
#include <poll.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <spdlog/spdlog.h>

#include "aura/plugin/errors.hpp"
#include "aura/plugin/host_services.hpp"
#include "aura/plugin/instance.hpp"
#include "aura/plugin/isolation_protocol.hpp"
#include "aura/plugin/library.hpp"

// Under AddressSanitizer, let a plugin's SIGSEGV end the runner by its signal, as it does
// in a normal build, so the host reports the signal (an ASan report would exit with 1).
extern "C" const char* __asan_default_options() { return "handle_segv=0:handle_sigbus=0:handle_sigfpe=0"; }

namespace {

using aura::plugin::wire::Message;
using aura::plugin::wire::Op;
namespace wire = aura::plugin::wire;

// Host services answered by the host, over the service channel. A host that is gone ends
// the runner.
class RemoteServices : public aura::plugin::HostServices {
 public:
  void log(const std::string&, aura_log_level level, std::string_view message) override {
    std::lock_guard lock(mutex_);
    if (!wire::send(wire::kServiceFd, Op::log, level, 0, std::string(message))) gone();
  }
  std::int64_t now_ns() override { return request(Op::now_ns, {}).a; }
  aura_status emit_evidence(const std::string&, nlohmann::json patch) override {
    return static_cast<aura_status>(request(Op::emit_evidence, patch.dump()).a);
  }
  std::string read_world() override { return request(Op::read_world, {}).body; }
  std::string read_task() override { return request(Op::read_task, {}).body; }
  std::string read_run() override {
    Message m = request(Op::read_run, {});
    return m.a == AURA_OK ? m.body : aura::plugin::no_run_json().dump();
  }
  aura_status model_chat(const std::string&, std::string_view request_json, std::string& response) override {
    Message m = request(Op::model_chat, std::string(request_json));
    response = std::move(m.body);
    return static_cast<aura_status>(m.a);
  }
  void run_finished(const std::string&, std::uint64_t run, std::int32_t state, std::string_view message) override {
    std::lock_guard lock(mutex_);
    if (!wire::send(wire::kServiceFd, Op::run_finished, static_cast<std::int64_t>(run), state, std::string(message)))
      gone();
  }

 private:
  [[noreturn]] static void gone() { std::_Exit(0); }
  Message request(Op op, const std::string& body) {
    std::lock_guard lock(mutex_);
    Message m;
    if (!wire::send(wire::kServiceFd, op, 0, 0, body) || wire::receive(wire::kServiceFd, m) != wire::ReadResult::ok)
      gone();
    return m;
  }
  std::mutex mutex_;
};

// The reason in a PluginCallError's message, without the host's "instance ...: call
// failed with STATUS: " prefix (the host adds its own).
std::string reason_of(const std::string& what) {
  const auto at = what.find(" failed with ");
  if (at == std::string::npos) return what;
  const auto colon = what.find(": ", at);
  return colon == std::string::npos ? what : what.substr(colon + 2);
}

class Runner {
 public:
  Runner(std::shared_ptr<const aura::plugin::LoadedPlugin> plugin, std::string instance)
      : plugin_(std::move(plugin)), instance_name_(std::move(instance)) {}

  // One command; false when the runner should exit.
  bool handle(const Message& m) {
    try {
      switch (m.op) {
        case Op::create:
          create(nlohmann::json::parse(m.body));
          return reply(AURA_OK, {});
        case Op::destroy:
          monitor_ = nullptr;
          executor_ = nullptr;
          engine_ = nullptr;
          instance_.reset();
          reply(AURA_OK, {});
          return false;
        case Op::start: need(monitor_).start(); return reply(AURA_OK, {});
        case Op::stop: need(monitor_).stop(); return reply(AURA_OK, {});
        case Op::on_frame: return on_frame(m.body);
        case Op::on_event: need(monitor_).on_event(m.body); return reply(AURA_OK, {});
        case Op::capabilities: {
          const auto caps = need(monitor_).capabilities();
          return reply(AURA_OK, caps ? caps->dump() : std::string());
        }
        case Op::served: return reply(AURA_OK, need(executor_).served().dump());
        case Op::skill_start: {
          const std::uint64_t run = need(executor_).start(m.body);
          return reply(AURA_OK, {}, static_cast<std::int64_t>(run));
        }
        case Op::skill_status: return status(static_cast<std::uint64_t>(m.a));
        case Op::skill_cancel: need(executor_).cancel(static_cast<std::uint64_t>(m.a)); return reply(AURA_OK, {});
        case Op::maintain: {
          const auto answer = need(executor_).maintain(nlohmann::json::parse(m.body));
          return answer ? reply(AURA_OK, answer->dump()) : reply(AURA_NOT_SUPPORTED, "maintain is not offered");
        }
        case Op::decide: return reply(AURA_OK, need(engine_).decide(m.body));
        case Op::reset: need(engine_).reset(); return reply(AURA_OK, {});
        case Op::describe: {
          const auto text = need(engine_).describe(m.body);
          return text ? reply(AURA_OK, *text) : reply(AURA_NOT_SUPPORTED, "describe is not offered");
        }
        default:
          return reply(AURA_INVALID_ARGUMENT, "unknown command " + std::to_string(static_cast<std::uint32_t>(m.op)));
      }
    } catch (const aura::plugin::PluginCallError& e) {
      return reply(e.status(), reason_of(e.what()));
    } catch (const std::exception& e) {
      return reply(AURA_ERROR, e.what());
    }
  }

 private:
  // The one instance of the runner, of its plugin's kind.
  void create(const nlohmann::json& config) {
    using aura::plugin::Kind;
    switch (plugin_->info().kind) {
      case Kind::monitor: {
        auto m = std::make_unique<aura::plugin::MonitorInstance>(plugin_, instance_name_, config, services_);
        monitor_ = m.get();
        instance_ = std::move(m);
        break;
      }
      case Kind::skill_executor: {
        auto e = std::make_unique<aura::plugin::SkillExecutorInstance>(plugin_, instance_name_, config, services_);
        executor_ = e.get();
        instance_ = std::move(e);
        break;
      }
      case Kind::decision_engine: {
        auto e = std::make_unique<aura::plugin::DecisionEngineInstance>(plugin_, instance_name_, config, services_);
        engine_ = e.get();
        instance_ = std::move(e);
        break;
      }
    }
  }

  template <class T>
  static T& need(T* instance) {
    if (!instance) throw std::runtime_error("the runner holds no instance of that kind (create first)");
    return *instance;
  }

  static bool reply(aura_status status, const std::string& body, std::int64_t b = 0) {
    return wire::send(wire::kCommandFd, Op::result, status, b, body);
  }

  bool status(std::uint64_t run) {
    const aura::plugin::RunStatus s = need(executor_).status(run);
    std::string body(sizeof(double), '\0');
    std::memcpy(body.data(), &s.progress, sizeof(double));
    body += s.message;
    return reply(AURA_OK, body, s.state);
  }

  bool on_frame(const std::string& body) {
    wire::FrameMeta meta;
    if (body.size() < sizeof meta) return reply(AURA_INVALID_ARGUMENT, "on_frame without its frame description");
    std::memcpy(&meta, body.data(), sizeof meta);
    if (meta.bytes > mapped_) {
      struct stat st {};
      if (::fstat(wire::kFrameFd, &st) != 0 || static_cast<std::uint64_t>(st.st_size) < meta.bytes)
        return reply(AURA_ERROR, "the frame memory is smaller than the frame");
      if (map_) ::munmap(map_, mapped_);
      map_ = ::mmap(nullptr, static_cast<std::size_t>(st.st_size), PROT_READ, MAP_SHARED, wire::kFrameFd, 0);
      if (map_ == MAP_FAILED) {
        map_ = nullptr;
        mapped_ = 0;
        return reply(AURA_ERROR, std::string("cannot map the frame memory: ") + std::strerror(errno));
      }
      mapped_ = static_cast<std::size_t>(st.st_size);
    }
    aura::plugin::FrameView v;
    v.width = meta.width;
    v.height = meta.height;
    v.stride = meta.stride;
    v.pixel_format = meta.pixel_format;
    v.timestamp_ns = meta.timestamp_ns;
    v.sequence = meta.sequence;
    v.stream = std::string_view(body).substr(sizeof meta);
    v.data = static_cast<const std::uint8_t*>(map_);
    need(monitor_).on_frame(v);
    return reply(AURA_OK, {});
  }

  std::shared_ptr<const aura::plugin::LoadedPlugin> plugin_;
  std::string instance_name_;
  RemoteServices services_;
  std::unique_ptr<aura::plugin::Instance> instance_;
  aura::plugin::MonitorInstance* monitor_ = nullptr;  // the instance, by kind
  aura::plugin::SkillExecutorInstance* executor_ = nullptr;
  aura::plugin::DecisionEngineInstance* engine_ = nullptr;
  void* map_ = nullptr;
  std::size_t mapped_ = 0;
};

nlohmann::json describe(const aura::plugin::LoadedPlugin& plugin) {
  const auto& info = plugin.info();
  const auto& m = plugin.monitor();
  const auto& e = plugin.skill_executor();
  const auto& d = plugin.decision_engine();
  const int kind = info.kind == aura::plugin::Kind::monitor          ? AURA_KIND_MONITOR
                   : info.kind == aura::plugin::Kind::skill_executor ? AURA_KIND_SKILL_EXECUTOR
                                                                     : AURA_KIND_DECISION_ENGINE;
  return {{"name", info.name},       {"version", info.version},        {"description", info.description},
          {"kind", kind},            {"abi_major", info.abi_major},    {"abi_minor", info.abi_minor},
          {"sdk_abi_minor", info.sdk_abi_minor}, {"path", info.path.string()}, {"config_schema", info.config_schema},
          {"has_on_event", m.on_event != nullptr}, {"has_capabilities", m.capabilities != nullptr},
          {"has_maintain", e.maintain != nullptr}, {"has_describe", d.describe != nullptr}};
}

// Ends the process when the host's end of the command channel closes.
void watch_host() {
  std::thread([] {
    pollfd p{wire::kCommandFd, POLLRDHUP, 0};
    while (true) {
      if (::poll(&p, 1, -1) > 0 && (p.revents & (POLLRDHUP | POLLHUP | POLLERR))) std::_Exit(0);
    }
  }).detach();
}

}  // namespace

int main(int argc, char** argv) {
  std::string plugin_path, name, instance;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string key = argv[i];
    if (key == "--plugin") plugin_path = argv[i + 1];
    else if (key == "--name") name = argv[i + 1];
    else if (key == "--instance") instance = argv[i + 1];
  }
  if (plugin_path.empty() || ::fcntl(wire::kCommandFd, F_GETFD) < 0) {
    std::cerr << "aura-plugin-runner: started by aura-host for an isolated plugin, not by hand\n"
                 "usage: aura-plugin-runner --plugin <file.so> --name <plugin> --instance <instance>\n";
    return 2;
  }
  spdlog::set_pattern("[%H:%M:%S.%e] [%l] [runner " + instance + "] %v");
  std::shared_ptr<const aura::plugin::LoadedPlugin> plugin;
  try {
    plugin = aura::plugin::load_plugin_library(plugin_path, name);
  } catch (const aura::plugin::PluginError& e) {
    wire::send(wire::kCommandFd, Op::hello, AURA_ERROR, static_cast<std::int64_t>(e.code()), e.what());
    return 3;
  }
  if (!wire::send(wire::kCommandFd, Op::hello, AURA_OK, 0, describe(*plugin).dump())) return 0;
  watch_host();
  Runner runner(plugin, instance);
  Message m;
  while (wire::receive(wire::kCommandFd, m) == wire::ReadResult::ok) {
    if (!runner.handle(m)) break;
  }
  return 0;
}
