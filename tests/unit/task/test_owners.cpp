// Field owners and monitors' writes on a copy of tasks/hand_layup: what the loader keeps,
// the replay monitor's derived writes and the --check warning about unowned shared writes.
#include <catch2/catch.hpp>

#include <algorithm>
#include <stdexcept>

#include "aura/task/loader.hpp"
#include "aura/task/owners.hpp"
#include "task_fixture.hpp"

using nlohmann::json;

namespace {

const std::filesystem::path kHandLayup = std::filesystem::path(AURA_SOURCE_DIR) / "tasks" / "hand_layup";

// hand_layup with a wrist IMU monitor (a second perception instance, so the plugin exists)
// that writes ppe_compliant, and the replay monitor enabled.
void add_imu(const TaskCopy& copy) {
  copy.patch("task_profile.json",
             json::parse(R"([{"op": "add", "path": "/workflow_config/monitors/-",
                              "value": {"name": "imu", "plugin": "perception", "writes": ["ppe_compliant"]}},
                             {"op": "replace", "path": "/workflow_config/monitors/2/enabled", "value": true}])"));
}

const aura::task::PluginUse& use(const aura::task::Task& task, const std::string& name) {
  for (const auto& m : task.profile.workflow.monitors)
    if (m.name == name) return m;
  FAIL("no monitor " << name);
  throw std::logic_error("unreachable");
}

bool contains(const std::vector<std::string>& items, const std::string& item) {
  return std::find(items.begin(), items.end(), item) != items.end();
}

}  // namespace

TEST_CASE("owners: loaded from state_schema.json and field_owners, and carried to read_task", "[task][owners]") {
  TaskCopy copy(kHandLayup, "owners_loaded");
  add_imu(copy);
  copy.patch("state_schema.json",
             json::parse(R"([{"op": "add", "path": "/variables/ppe_compliant/owners", "value": ["imu"]}])"));
  copy.patch("task_profile.json",
             json::parse(R"([{"op": "add", "path": "/field_owners", "value": {"resin_bottle.location": ["perception"]}}])"));
  const aura::task::Task task = aura::task::load_task(copy.dir());
  CHECK(task.state.find("ppe_compliant")->owners == std::vector<std::string>{"imu"});
  CHECK(task.field_owners() == std::map<std::string, std::vector<std::string>>{
                                   {"ppe_compliant", {"imu"}}, {"resin_bottle.location", {"perception"}}});
  CHECK(use(task, "imu").writes == std::vector<std::string>{"ppe_compliant"});
  const json described = aura::task::to_read_task_json(task);
  CHECK(described["state_schema"]["variables"]["ppe_compliant"]["owners"] == json{"imu"});
  CHECK(described["profile"]["field_owners"]["resin_bottle.location"] == json{"perception"});

  // replay writes every variable but the IMU's, and every step.
  const std::vector<std::string> variables = aura::task::replay_variables(task, use(task, "replay"));
  CHECK(variables.size() == task.state.variables.size() - 1);
  CHECK_FALSE(contains(variables, "ppe_compliant"));
  CHECK(contains(variables, "resin_added"));
  const auto writes = aura::task::monitor_writes(task);
  REQUIRE(writes.count("replay"));
  CHECK(contains(writes.at("replay"), "steps.mix_resin"));
  CHECK(writes.at("imu") == std::vector<std::string>{"ppe_compliant"});
  CHECK_FALSE(writes.count("perception"));  // declares nothing
  CHECK(aura::task::shared_write_warnings(task).empty());
}

TEST_CASE("owners: --check warns when two monitors write a field nobody owns", "[task][owners]") {
  TaskCopy copy(kHandLayup, "owners_shared");
  add_imu(copy);
  const aura::task::Task task = aura::task::load_task(copy.dir());
  CHECK(contains(aura::task::replay_variables(task, use(task, "replay")), "ppe_compliant"));
  const auto warnings = aura::task::shared_write_warnings(task);
  REQUIRE(warnings.size() == 1);
  CHECK(warnings[0].file == task.files.profile.string());
  CHECK(warnings[0].pointer == use(task, "imu").pointer + "/writes");
  CHECK(warnings[0].message.find("the monitors replay, imu all write \"ppe_compliant\" and none owns it") !=
        std::string::npos);
  CHECK(warnings[0].message.find("\"owners\": [\"replay\"] on the variable in state_schema.json") != std::string::npos);

  // The replay's own variables list takes the field out of its writes; a disabled monitor
  // writes nothing.
  TaskCopy listed(kHandLayup, "owners_listed");
  add_imu(listed);
  listed.patch("task_profile.json",
               json::parse(R"([{"op": "add", "path": "/workflow_config/monitors/2/config/variables",
                                "value": ["resin_added", "current_phase"]}])"));
  const aura::task::Task narrowed = aura::task::load_task(listed.dir());
  CHECK(aura::task::replay_variables(narrowed, use(narrowed, "replay")) ==
        std::vector<std::string>{"resin_added", "current_phase"});
  CHECK(aura::task::shared_write_warnings(narrowed).empty());
}
