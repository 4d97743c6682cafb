// Recovery from a protective stop through the runtime: the prog executor drives the fake UR
// controller (real sockets), the behaviour tree dispatches the skill, a cell monitor reports
// whether someone is in the cell. A protective stop mid-skill fails the run; RecoverRobot is
// refused while the safety rule holds, then clears the stop once it does not; the engine
// dispatches the interrupted skill again and it succeeds; evidence and decisions record the
// stop and both recovery outcomes.
#include <catch2/catch.hpp>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <thread>

#include <nlohmann/json.hpp>

#include "aura/plugin/registry.hpp"
#include "aura/runtime/runtime.hpp"
#include "aura/task/loader.hpp"
#include "fake_ur_controller.hpp"
#include "temp_dir.hpp"

namespace fs = std::filesystem;
using aura::runtime::CommandResult;
using nlohmann::json;

namespace {

bool wait_for(const std::function<bool()>& done, double timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < end) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return done();
}

std::vector<json> jsonl(const fs::path& file) {
  std::vector<json> rows;
  std::ifstream in(file);
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) rows.push_back(json::parse(line));
  return rows;
}

// The runs the runtime has published (skill, state), oldest first.
json runs(aura::runtime::Runtime& runtime) { return (*runtime.control().status()).value("runs", json::array()); }

bool person_in_cell(const aura::runtime::Runtime& runtime) {
  const auto snapshot = runtime.world().snapshot();
  return snapshot && snapshot->json().value("state", json::object()).value("person_in_cell", false);
}

// The events of every evidence row from `source`, in order.
std::vector<json> events_from(const std::vector<json>& evidence, const std::string& source) {
  std::vector<json> out;
  for (const auto& row : evidence)
    if (row["source"] == source && row["patch"].contains("events"))
      for (const auto& e : row["patch"]["events"]) out.push_back(e);
  return out;
}

}  // namespace

TEST_CASE("recovery: refused while a safety rule holds, accepted after, and the interrupted skill runs again") {
  aura::test::FakeUrOptions controller;
  controller.unlock_delay_s = 0.3;
  aura::test::FakeUrController fake(controller);
  const aura::action::UrConfig c = fake.backend_config();
  const json backend = {{"ur", {{"host", c.host}, {"rtde_port", c.rtde_port}, {"secondary_port", c.secondary_port},
                                {"dashboard_port", c.dashboard_port}, {"gripper_port", c.gripper_port},
                                {"rtde_frequency", 500}, {"reconnect_interval_s", 0.05}}}};
  aura::task::LoadOptions load;
  load.overrides = {"workflow_config.skill_executors.prog.config.backend=" + backend.dump()};
  const aura::task::Task task = aura::task::load_task(RECOVERY_TEST_TASK_DIR, load);
  aura::plugin::Registry registry(aura::plugin::SearchPath::standard(
      fs::path(RECOVERY_TEST_TASK_DIR), {RECOVERY_TEST_PLUGIN_DIR, AURA_BINARY_DIR "/lib/aura/plugins"}, "", {}));
  aura::test::TempDir dir;
  aura::runtime::StopRequest stop;
  aura::runtime::RunOptions options;
  options.stop = &stop;
  options.source = "pattern:64x48@30:60";
  options.clock = aura::runtime::ClockMode::live;
  options.out_dir = dir.path() / "out";
  aura::runtime::Runtime runtime(task, options, registry);
  aura::runtime::RunResult result;
  std::thread cycle([&] { result = runtime.run(); });
  auto& control = runtime.control();

  // The engine dispatches move_part; the controller stops it on the way.
  REQUIRE(wait_for([&] { return fake.moving(); }, 20));
  fake.protective_stop();
  REQUIRE(wait_for([&] { return runs(runtime).size() == 1; }, 10));
  CHECK(runs(runtime)[0]["skill"] == "move_part");
  CHECK(runs(runtime)[0]["state"] == "failed");

  // Someone is in the cell: the recovery is refused, naming the rule; nothing is sent.
  CHECK(control.submit(aura::runtime::Utterance{"person enters", "test"}).get().ok);
  REQUIRE(wait_for([&] { return person_in_cell(runtime); }, 5));
  const CommandResult refused = control.submit(aura::runtime::RecoverRobot{}).get();
  CHECK_FALSE(refused.ok);
  CHECK(refused.code == "safety");
  CHECK(refused.message == "recovery refused by safety rule person_in_cell: Someone is in the robot's cell.");
  CHECK(fake.safety_mode() == 3);
  for (const auto& command : fake.dashboard_commands()) CHECK(command != "unlock protective stop");
  // Until recovered, the engine does not dispatch the failed skill again.
  CHECK(runs(runtime).size() == 1);
  CHECK_FALSE(fake.moving());

  // The cell is clear: the stop is cleared, and the interrupted skill runs to success.
  CHECK(control.submit(aura::runtime::Utterance{"person leaves", "test"}).get().ok);
  REQUIRE(wait_for([&] { return !person_in_cell(runtime); }, 5));
  std::this_thread::sleep_for(std::chrono::milliseconds(400));  // past the controller's unlock delay
  const CommandResult recovered = control.submit(aura::runtime::RecoverRobot{}).get();
  CHECK(recovered.ok);
  CHECK(recovered.message == "prog: cleared: the controller reports safety mode NORMAL and robot mode RUNNING");
  CHECK(fake.safety_mode() == 1);
  REQUIRE(wait_for([&] { return runs(runtime).size() == 2; }, 20));
  CHECK(runs(runtime)[1]["skill"] == "move_part");
  CHECK(runs(runtime)[1]["state"] == "succeeded");
  stop.request();
  cycle.join();
  CHECK(result.stopped_by == "signal");

  // evidence.jsonl: the stop (from the executor), the refusal and the recovery (runtime).
  const auto evidence = jsonl(dir.path() / "out" / "evidence.jsonl");
  const auto from_prog = events_from(evidence, "prog");
  const bool stop_recorded = std::any_of(from_prog.begin(), from_prog.end(), [](const json& e) {
    return e["type"] == "robot_safety" && e["skill"] == "move_part" &&
           e["message"] == "the controller reports safety mode PROTECTIVE_STOP";
  });
  CHECK(stop_recorded);
  const auto from_runtime = events_from(evidence, "runtime");
  std::vector<json> recovery;
  for (const auto& e : from_runtime)
    if (e["type"] == "robot_recovery_refused" || e["type"] == "robot_recovered") recovery.push_back(e);
  REQUIRE(recovery.size() == 2);
  CHECK(recovery[0]["type"] == "robot_recovery_refused");
  CHECK(recovery[0]["reason"] == "safety");
  CHECK(recovery[1]["type"] == "robot_recovered");
  const json& answer = recovery[1]["executors"]["prog"];
  CHECK(answer["cleared"] == true);
  CHECK(answer["done"] == json::array({"close safety popup: closing safety popup",
                                       "unlock protective stop: Protective stop releasing"}));
  CHECK(answer["safety_mode"] == "NORMAL");
  CHECK(answer["interrupted_run"] == 1);

  // decisions.jsonl: the task's reactive rules spoke on both events; the skill ran twice.
  const auto decisions = jsonl(dir.path() / "out" / "decisions.jsonl");
  const auto spoke = [&](const std::string& text) {
    return std::any_of(decisions.begin(), decisions.end(),
                       [&](const json& d) { return d["decision"] == "SPEAK" && d.value("message", "") == text; });
  };
  CHECK(spoke("The robot is in a protective stop; clear the cell and recover it."));
  CHECK(spoke("The robot has recovered."));
  const auto dispatched = std::count_if(decisions.begin(), decisions.end(), [](const json& d) {
    return d["decision"] == "EXECUTE_ACTION" && d["action"] == "move_part";
  });
  CHECK(dispatched == 2);
}
