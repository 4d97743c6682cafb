// A stop and a process-isolated skill executor (EmergencyStop, Instance::interrupt_if_busy):
// an executor hung inside a call is killed by the stop within its grace (the arm stops with
// its process) instead of holding the stop for the call's deadline; a free executor is
// only cancelled, its runner kept.
#include <catch2/catch.hpp>

#include <chrono>
#include <future>
#include <string>
#include <thread>

#include "aura/plugin/instance.hpp"
#include "aura/plugin/isolation.hpp"
#include "aura/runtime/emergency_stop.hpp"

using namespace aura::plugin;
using Clock = std::chrono::steady_clock;

namespace {

std::filesystem::path fixture(const std::string& name) {
  return std::filesystem::path(AURA_BINARY_DIR) / "fixtures/plugins" / ("aura_" + name + ".so");
}

struct IsolatedExecutor {
  IsolatedExecutor(const std::string& plugin, const nlohmann::json& config, double deadline_s)
      : loaded(load_isolated_plugin(fixture(plugin), plugin, Kind::skill_executor)),
        instance(loaded, "prog", isolated_config(*loaded, "prog", config, iso(deadline_s)), services) {}
  static aura::task::Isolation iso(double deadline_s) {
    aura::task::Isolation i;
    i.process = true;
    i.deadline_s = deadline_s;
    return i;
  }
  DefaultHostServices services;
  std::shared_ptr<const LoadedPlugin> loaded;
  SkillExecutorInstance instance;
};

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

}  // namespace

TEST_CASE("a stop kills an isolated executor hung in a call instead of waiting for its deadline") {
  IsolatedExecutor e("fixture_executor_hang", {{"after_calls", 1}}, 30.0);
  const std::uint64_t run = e.instance.start(R"({"skill": "pick"})");
  aura::runtime::EmergencyStop stop;
  stop.arm(&e.instance, run, "pick");
  auto hung = std::async(std::launch::async, [&]() -> std::string {
    try {
      e.instance.status(run);  // the second call: it never returns by itself
      return "returned";
    } catch (const PluginCallError& err) {
      return err.what();
    }
  });
  REQUIRE(hung.wait_for(std::chrono::milliseconds(300)) == std::future_status::timeout);  // it hangs
  const auto t0 = Clock::now();
  const aura::runtime::StopSent sent = stop.trigger("operator", "the stop button");
  const double took = seconds_since(t0);
  INFO(sent.error);
  CHECK(sent.error.empty());
  CHECK(sent.skill == "pick");
  CHECK(took >= 0.25);  // it gave the call its grace first
  CHECK(took < 5.0);    // ... and did not wait for the 30 s deadline
  REQUIRE(hung.wait_for(std::chrono::seconds(5)) == std::future_status::ready);
  const std::string failure = hung.get();
  CHECK(failure.find("killed by a stop (operator: the stop button) during status") != std::string::npos);
  const auto state = e.instance.isolation();
  CHECK(state->down);
  REQUIRE(state->faults.size() == 1);
  CHECK(state->faults[0].find("killed by a stop") != std::string::npos);
}

TEST_CASE("a stop only cancels an isolated executor that is free") {
  IsolatedExecutor e("fixture_executor", nlohmann::json::object(), 30.0);
  const std::uint64_t run = e.instance.start(R"({"skill": "pick"})");
  const auto pid = e.instance.isolation()->pid;
  aura::runtime::EmergencyStop stop;
  stop.arm(&e.instance, run, "pick");
  const aura::runtime::StopSent sent = stop.trigger("operator", "the stop button");
  CHECK(sent.error.empty());
  const auto state = e.instance.isolation();
  CHECK_FALSE(state->down);
  CHECK(state->pid == pid);
  CHECK(state->faults.empty());
  // The fixture's cancel ended the run: the next start is taken (it refuses one while a run is active).
  CHECK(e.instance.start(R"({"skill": "place"})") == run + 1);
  CHECK_FALSE(e.instance.interrupt_if_busy(std::chrono::milliseconds(10), "idle"));
}
