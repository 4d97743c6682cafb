// The prog executor as a host sees it: build/lib/aura/plugins/aura_prog.so opened with dlopen
// once and driven through the real C ABI by a host table whose clock the test controls.
// Host records evidence, logs and completions, and serves the task and the world it is
// given (world() is a function, so a test can move a person or an object between reads).
// Shared by test_prog_executor, test_prog_separation and test_prog_live_scene.
#pragma once

#include <aura/plugin.h>

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "aura/action/kinematics.hpp"

namespace prog_test {

constexpr std::int64_t kMs = 1'000'000;

std::string view(aura_string_view s);
aura_string_view view(const std::string& s);

// The task JSON the host serves: `dir` as task_dir, its named_positions.json, and `skills`.
std::string task_json(const std::string& name, const std::filesystem::path& dir, const nlohmann::json& skills);

struct Host {
  std::mutex mutex;
  std::atomic<std::int64_t> now{1'000 * kMs};  // host time (ns) unless wall_clock
  bool wall_clock = false;
  std::string task;
  std::function<std::string()> world = [] { return std::string("{}"); };
  std::vector<nlohmann::json> evidence;
  std::vector<std::string> logs;
  std::vector<std::pair<std::uint64_t, std::int32_t>> finished;
  std::vector<std::string> finished_messages;
  aura_host_api api{};

  explicit Host(std::string task_json);
  Host(const Host&) = delete;
  Host& operator=(const Host&) = delete;

  aura_host_context* ctx() { return reinterpret_cast<aura_host_context*>(this); }
  double now_s();
  // Events of every evidence patch so far whose type starts with `prefix`, in order.
  std::vector<nlohmann::json> events(const std::string& prefix);
  // The arm's joints in the newest evidence that carries extensions.robot.joints.
  std::optional<aura::action::Joints> last_joints();
};

// The plugin's descriptor (the library stays open for the test program's life).
const aura_plugin_descriptor& prog_plugin();

// One executor instance; create must succeed (the plugin's error is shown when it does not).
struct Instance {
  const aura_plugin_descriptor* d;
  aura_instance* self = nullptr;
  Instance(Host& host, const std::string& config);
  ~Instance() { d->destroy(self); }
  Instance(const Instance&) = delete;
  Instance& operator=(const Instance&) = delete;

  const aura_skill_executor_api& x() const { return *d->skill_executor; }
  std::string error() const { return view(d->last_error(self)); }
  aura_status start(const nlohmann::json& invocation, std::uint64_t& run);
  aura_run_status status(std::uint64_t run, aura_status* rc = nullptr);
  std::string maintain(const nlohmann::json& request, aura_status& rc);
};

}  // namespace prog_test
