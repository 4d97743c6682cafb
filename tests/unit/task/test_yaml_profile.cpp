// A YAML profile loads to the same JSON as its JSON equivalent; YAML scalars are typed as
// YAML 1.2 core (quoted stays string).
#include <catch2/catch.hpp>

#include "aura/task/loader.hpp"
#include "task_fixture.hpp"

TEST_CASE("the tea YAML profile and its JSON equivalent load to the same task", "[task][yaml]") {
  const std::filesystem::path tea = std::filesystem::path(AURA_SOURCE_DIR) / "tasks/tea_preparation";
  const aura::task::Task from_yaml = aura::task::load_task(tea);
  CHECK(from_yaml.files.profile.filename() == "task_profile.yaml");
  CHECK(from_yaml.profile_json["workflow_config"]["monitors"][0]["every_s"] == 1.0);
  CHECK(from_yaml.profile_json["workflow_config"]["monitors"][0]["slow"] == true);
  CHECK(from_yaml.profile_json["workflow_config"]["monitors"][2]["enabled"] == false);
  CHECK(from_yaml.profile_json["model_endpoints"]["default"]["max_retries"] == 3);

  TaskCopy copy(tea, "yaml_as_json");
  copy.remove("task_profile.yaml");
  copy.write_json("task_profile.json", from_yaml.profile_json);
  const aura::task::Task from_json = aura::task::load_task(copy.dir());
  CHECK(from_json.profile_json == from_yaml.profile_json);
  CHECK(aura::task::dag_to_dot(from_json) == aura::task::dag_to_dot(from_yaml));
  CHECK(from_json.profile.reactive_rules.size() == from_yaml.profile.reactive_rules.size());
}

TEST_CASE("YAML scalars: quoted strings stay strings, plain ones are typed", "[task][yaml]") {
  const std::filesystem::path tea = std::filesystem::path(AURA_SOURCE_DIR) / "tasks/tea_preparation";
  TaskCopy copy(tea, "yaml_scalars");
  copy.write("task_profile.yaml",
             "name: \"true\"\n"
             "description: '42'\n"
             "workflow_config:\n"
             "  decision_engine: {plugin: hybrid_bt, mode: bt-only}\n"
             "  skill_executors: [{name: prog, plugin: prog}]\n"
             "  loop: {rate_hz: 2.5, max_cycles: 10}\n");
  const aura::task::Task task = aura::task::load_task(copy.dir());
  CHECK(task.profile.name == "true");
  CHECK(task.profile.description == "42");
  CHECK(task.profile.workflow.loop.rate_hz == 2.5);
  CHECK(task.profile.workflow.loop.max_cycles == 10);
}

TEST_CASE("a YAML alias bomb is refused by its expanded size, not expanded", "[task][yaml]") {
  const std::filesystem::path tea = std::filesystem::path(AURA_SOURCE_DIR) / "tasks/tea_preparation";
  TaskCopy copy(tea, "yaml_alias_bomb");
  // Nine levels of ten aliases each: 10^9 values once expanded, in 12 lines.
  std::string text = "a0: &a0 [x, x, x, x, x, x, x, x, x, x]\n";
  for (int i = 1; i <= 9; ++i) {
    const std::string level = std::to_string(i);
    std::string prev = "*a";
    prev += std::to_string(i - 1);
    text.append("a").append(level).append(": &a").append(level).append(" [").append(prev);
    for (int k = 1; k < 10; ++k) text.append(", ").append(prev);
    text += "]\n";
  }
  copy.write("task_profile.yaml", text);
  try {
    aura::task::load_task(copy.dir());
    FAIL("the bomb loaded");
  } catch (const aura::DiagnosticError& e) {
    REQUIRE(e.diagnostics().size() == 1);
    CHECK_THAT(e.diagnostics()[0].message,
               Catch::Contains("found more than 100000 values (aliases count each time they are used)"));
    CHECK_THAT(e.diagnostics()[0].file, Catch::EndsWith("task_profile.yaml"));
  }
}

TEST_CASE("a YAML text over the size limit is refused before it is parsed", "[task][yaml]") {
  const std::filesystem::path tea = std::filesystem::path(AURA_SOURCE_DIR) / "tasks/tea_preparation";
  TaskCopy copy(tea, "yaml_too_big");
  std::string text = "name: tea\ndescription: \"";
  text.append(17u << 20, 'x');
  text += "\"\n";
  copy.write("task_profile.yaml", text);
  try {
    aura::task::load_task(copy.dir());
    FAIL("the file loaded");
  } catch (const aura::DiagnosticError& e) {
    REQUIRE(e.diagnostics().size() >= 1);
    CHECK_THAT(e.diagnostics()[0].message, Catch::Contains("more than the limit of 16777216 bytes"));
  }
}
