// What aura-host --check finds beyond the task loader (aura/host/task_check.hpp): the
// broken-program cases of tests/fixtures/broken_tasks/cases.json ("stage": "check") through
// the real .prog parser, the twin's script, and where the DAG's step states come from.
#include <catch2/catch.hpp>

#include <fstream>

#include "../task/task_fixture.hpp"
#include "aura/host/task_check.hpp"
#include "aura/task/loader.hpp"

using aura::Diagnostic;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

const fs::path kSource(AURA_SOURCE_DIR);
const fs::path kFixtures = kSource / "tests/fixtures/broken_tasks";

std::string listing(const std::vector<Diagnostic>& diagnostics) {
  std::string out;
  for (const Diagnostic& d : diagnostics) out += "  " + d.to_string() + "\n";
  return out.empty() ? "  (no diagnostics)\n" : out;
}

bool ends_with(const std::string& text, const std::string& suffix) {
  return text.size() >= suffix.size() && text.compare(text.size() - suffix.size(), suffix.size(), suffix) == 0;
}

aura::task::Task load(const fs::path& dir, std::vector<std::string> overrides = {}) {
  aura::task::LoadOptions options;
  options.overrides = std::move(overrides);
  return aura::task::load_task(dir, options);
}

}  // namespace

TEST_CASE("every shipped task's programs and twin script pass the check", "[runtime][check]") {
  for (const char* name : {"hand_layup", "tea_preparation", "cuboid_sorting"}) {
    INFO("task " << name);
    const auto task = load(kSource / "tasks" / name);
    const auto programs = aura::host::check_task_programs(task);
    INFO(listing(programs));
    CHECK(programs.empty());
    const auto twin = aura::host::check_twin_script(task);
    INFO(listing(twin));
    CHECK(twin.empty());
  }
}

TEST_CASE("broken programs fail the check with the .prog parser's file:line:column message", "[runtime][check]") {
  std::ifstream in(kFixtures / "cases.json");
  const json cases = json::parse(in).at("cases");
  int checked = 0;
  for (const json& broken : cases) {
    if (broken.value("stage", "load") != "check") continue;
    const std::string name = broken.at("name").get<std::string>();
    TaskCopy copy(kSource / "tasks" / broken.at("base").get<std::string>(), name);
    if (broken.contains("patch"))
      for (const auto& [file, operations] : broken["patch"].items()) copy.patch(file, operations);
    if (broken.contains("overlay")) copy.overlay(kFixtures / broken["overlay"].get<std::string>());
    const auto diagnostics = aura::host::check_task_programs(load(copy.dir()));
    const json& expect = broken.at("expect");
    INFO("case " << name << ": expected " << expect.dump() << "\ngot:\n" << listing(diagnostics));
    bool found = false;
    for (const Diagnostic& d : diagnostics) {
      CHECK(d.file.rfind(copy.dir().string(), 0) == 0);
      CHECK(d.line > 0);
      CHECK(d.column > 0);
      CHECK(d.message.find("expected") != std::string::npos);
      found = found || (ends_with(d.file, expect.at("file").get<std::string>()) && d.line == expect.at("line").get<int>() &&
                        d.message.find(expect.at("message").get<std::string>()) != std::string::npos);
    }
    CHECK(found);
    ++checked;
  }
  CHECK(checked >= 5);
}

TEST_CASE("a program no skill reaches is checked too, as a template", "[runtime][check]") {
  TaskCopy copy(kSource / "tasks/hand_layup", "orphan_program");
  copy.write("programs/spare.prog", "# reached by no skill\nmovej(home)\nwait(1\n");
  const auto diagnostics = aura::host::check_task_programs(load(copy.dir()));
  INFO(listing(diagnostics));
  REQUIRE(diagnostics.size() == 1);
  CHECK(ends_with(diagnostics[0].file, "programs/spare.prog"));
  CHECK(diagnostics[0].line == 3);
  CHECK(diagnostics[0].message == "found an unclosed '(', expected ')'");
}

TEST_CASE("a broken twin.json fails the check naming the file and pointer", "[runtime][check]") {
  TaskCopy copy(kSource / "tasks/hand_layup", "twin_broken");
  json twin = copy.read_json("twin.json");
  twin["seed"] = "seven";
  copy.write_json("twin.json", twin);
  const auto diagnostics = aura::host::check_twin_script(load(copy.dir()));
  INFO(listing(diagnostics));
  REQUIRE_FALSE(diagnostics.empty());
  CHECK(ends_with(diagnostics[0].file, "twin.json"));
  CHECK(diagnostics[0].pointer == "/seed");
}

TEST_CASE("step states: needed when the engine dispatches after steps, provided by step_states monitors",
          "[runtime][check]") {
  using aura::host::missing_step_states;
  using aura::host::step_state_sources;
  const fs::path hand_layup = kSource / "tasks/hand_layup";

  const auto as_written = step_state_sources(load(hand_layup));
  CHECK(as_written.needed_by == std::vector<std::string>{"move_resin_to_workplace", "move_hardener_to_workplace",
                                                         "return_resin_to_storage", "consolidate_with_roller_force"});
  CHECK(as_written.enabled.empty());
  CHECK(as_written.disabled == std::vector<std::string>{"intent", "replay", "observed_progress"});
  const auto missing = missing_step_states(as_written);
  REQUIRE(missing);
  CHECK(missing->find("no enabled monitor provides step states") != std::string::npos);
  CHECK(missing->find("--set workflow_config.monitors.intent.enabled=true") != std::string::npos);

  const auto replay = step_state_sources(load(hand_layup, {"workflow_config.monitors.replay.enabled=true"}));
  CHECK(replay.enabled == std::vector<std::string>{"replay"});
  CHECK_FALSE(missing_step_states(replay));
  const auto observed =
      step_state_sources(load(hand_layup, {"workflow_config.monitors.observed_progress.enabled=true"}));
  CHECK(observed.enabled == std::vector<std::string>{"observed_progress"});
  CHECK_FALSE(missing_step_states(observed));

  // No engine: nothing waits for steps.
  const auto no_engine =
      step_state_sources(load(hand_layup, {"workflow_config.decision_engine.enabled=false"}));
  CHECK(no_engine.needed_by.empty());
  CHECK_FALSE(missing_step_states(no_engine));

  // cuboid_sorting dispatches nothing after steps (goal-driven): no need.
  CHECK(step_state_sources(load(kSource / "tasks/cuboid_sorting")).needed_by.empty());
}
