#include "prog_harness.hpp"

#include <catch2/catch.hpp>
#include <dlfcn.h>

#include <chrono>
#include <fstream>

namespace prog_test {

using nlohmann::json;
namespace fs = std::filesystem;

std::string view(aura_string_view s) { return {s.data ? s.data : "", s.size}; }
aura_string_view view(const std::string& s) { return {s.data(), s.size()}; }

std::string task_json(const std::string& name, const fs::path& dir, const json& skills) {
  json named;
  std::ifstream(dir / "named_positions.json") >> named;
  return json{{"name", name}, {"task_dir", dir.string()}, {"named_positions", named}, {"skills", skills}}.dump();
}

namespace {
Host& host_of(aura_host_context* c) { return *reinterpret_cast<Host*>(c); }
}  // namespace

Host::Host(std::string task_text) : task(std::move(task_text)) {
  api.struct_size = sizeof(aura_host_api);
  api.abi_major = AURA_ABI_VERSION_MAJOR;
  api.abi_minor = AURA_ABI_VERSION_MINOR;
  api.log = [](aura_host_context* c, aura_log_level, aura_string_view m) {
    Host& h = host_of(c);
    std::lock_guard l(h.mutex);
    h.logs.push_back(view(m));
  };
  api.now_ns = [](aura_host_context* c) -> std::int64_t {
    Host& h = host_of(c);
    if (!h.wall_clock) return h.now.load();
    return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch()).count();
  };
  api.emit_evidence = [](aura_host_context* c, aura_string_view patch) -> aura_status {
    Host& h = host_of(c);
    std::lock_guard l(h.mutex);
    h.evidence.push_back(json::parse(view(patch)));
    return AURA_OK;
  };
  api.read_world = [](aura_host_context* c, aura_string_callback cb, void* user) -> aura_status {
    const std::string w = host_of(c).world();
    cb(user, view(w));
    return AURA_OK;
  };
  api.read_task = [](aura_host_context* c, aura_string_callback cb, void* user) -> aura_status {
    cb(user, view(host_of(c).task));
    return AURA_OK;
  };
  api.model_chat = nullptr;
  api.run_finished = [](aura_host_context* c, std::uint64_t run, std::int32_t state, aura_string_view m) {
    Host& h = host_of(c);
    std::lock_guard l(h.mutex);
    h.finished.emplace_back(run, state);
    h.finished_messages.push_back(view(m));
  };
}

double Host::now_s() { return static_cast<double>(api.now_ns(ctx())) * 1e-9; }

std::vector<json> Host::events(const std::string& prefix) {
  std::lock_guard l(mutex);
  std::vector<json> out;
  for (const auto& e : evidence)
    for (const auto& ev : e.value("events", json::array()))
      if (ev.value("type", "").rfind(prefix, 0) == 0) out.push_back(ev);
  return out;
}

std::optional<aura::action::Joints> Host::last_joints() {
  std::lock_guard l(mutex);
  for (auto it = evidence.rbegin(); it != evidence.rend(); ++it) {
    const json* robot = nullptr;
    if (it->contains("extensions") && (*it)["extensions"].contains("robot")) robot = &(*it)["extensions"]["robot"];
    if (!robot || !robot->contains("joints")) continue;
    aura::action::Joints q;
    for (int i = 0; i < 6; ++i) q[i] = (*robot)["joints"][static_cast<std::size_t>(i)].get<double>();
    return q;
  }
  return std::nullopt;
}

const aura_plugin_descriptor& prog_plugin() {
  static const aura_plugin_descriptor* descriptor = [] {
    const fs::path plugin = fs::path(AURA_BINARY_DIR) / "lib/aura/plugins/aura_prog.so";
    void* handle = ::dlopen(plugin.c_str(), RTLD_NOW | RTLD_LOCAL);
    INFO(plugin.string());
    REQUIRE(handle != nullptr);
    auto entry = reinterpret_cast<aura_plugin_entry_fn>(::dlsym(handle, AURA_PLUGIN_ENTRY_NAME));
    REQUIRE(entry != nullptr);
    const aura_plugin_descriptor* d = entry(AURA_ABI_VERSION_MAJOR, AURA_ABI_VERSION_MINOR);
    REQUIRE(d != nullptr);
    return d;
  }();
  return *descriptor;
}

Instance::Instance(Host& host, const std::string& config) : d(&prog_plugin()) {
  const aura_status s = d->create(&host.api, host.ctx(), view(config), &self);
  INFO(view(d->last_error(nullptr)));
  REQUIRE(s == AURA_OK);
}

aura_status Instance::start(const json& invocation, std::uint64_t& run) {
  const std::string text = invocation.dump();
  return x().start(self, view(text), &run);
}

aura_run_status Instance::status(std::uint64_t run, aura_status* rc) {
  aura_run_status st{};
  st.struct_size = sizeof(st);
  const aura_status s = x().status(self, run, &st);
  if (rc) *rc = s;
  return st;
}

std::string Instance::maintain(const json& request, aura_status& rc) {
  const std::string text = request.dump();
  std::string answer;
  rc = x().maintain(self, view(text), [](void* user, aura_string_view v) { *static_cast<std::string*>(user) = view(v); },
                    &answer);
  return answer;
}

}  // namespace prog_test
