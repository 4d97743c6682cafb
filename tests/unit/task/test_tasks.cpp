// The shipped tasks load with zero diagnostics and have the shape the paper describes.
#include <catch2/catch.hpp>

#include <cmath>
#include <set>

#include "aura/action/program.hpp"
#include "aura/task/loader.hpp"

using namespace aura::task;

namespace {
const std::filesystem::path kTasks = std::filesystem::path(AURA_SOURCE_DIR) / "tasks";

Task load_or_report(const std::filesystem::path& dir) {
  try {
    return load_task(dir);
  } catch (const aura::DiagnosticError& e) {
    FAIL("task " << dir << " has diagnostics:\n" << e.what());
  }
  throw std::logic_error("unreachable");
}

void check_positions_reachable(const Task& task) {
  for (const auto& [name, position] : task.named_positions) {
    INFO(task.name << ": " << name);
    if (position.joints)
      for (double q : *position.joints) CHECK(std::abs(q) <= 2 * M_PI);
    if (position.pose) {
      const auto& p = position.pose->position;
      CHECK(std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]) < 0.85);
      CHECK(p[2] > 0.0);
    }
  }
}
}  // namespace

TEST_CASE("hand_layup loads and matches paper §4.3.1", "[task][tasks]") {
  const Task task = load_or_report(kTasks / "hand_layup");
  CHECK(task.name == "hand_layup");
  CHECK(task.dag.nodes.size() == 18);
  REQUIRE(task.dag.phases.size() == 5);
  CHECK(task.dag.nodes_in_phase("resin_preparation").size() == 6);  // start + five steps
  CHECK(task.dag.nodes_in_phase("layup").size() == 8);
  CHECK(task.dag.nodes_in_phase("cleanup").size() == 2);
  CHECK(task.dag.terminal == std::vector<std::string>{"task_complete"});
  CHECK(task.state.variables.size() == 15);
  CHECK(task.skills.size() == 14);
  CHECK(task.dag.find("return_hardener_bottle")->assignee == Assignee::human);
  CHECK(task.dag.find("return_resin_bottle")->assignee == Assignee::robot);

  std::set<std::string> automatic;
  for (const Skill& skill : task.skills)
    if (skill.auto_dispatch()) automatic.insert(skill.id);
  CHECK(automatic == std::set<std::string>{"move_resin_to_workplace", "move_hardener_to_workplace",
                                           "consolidate_with_roller_force", "return_resin_to_storage"});
  for (const char* id : {"resin_bottle", "hardener_bottle", "mixing_cup", "brushes", "roller", "weigh_scale", "mold",
                         "fiberglass_sheets"})
    CHECK(task.scene.find_object(id));
  for (const Skill& skill : task.skills) {
    INFO(skill.id);
    REQUIRE(skill.program);
    CHECK(std::filesystem::exists(task.dir / *skill.program));
  }
  const auto& workflow = task.profile.workflow;
  REQUIRE(workflow.monitors.size() == 9);
  CHECK(workflow.monitors[2].name == "replay");
  CHECK_FALSE(workflow.monitors[2].enabled);
  // The monitors of issue #13 are listed, switched off (docs/monitors.md).
  for (std::size_t i = 3; i < 8; ++i) CHECK_FALSE(workflow.monitors[i].enabled);
  CHECK(workflow.monitors[3].name == "gesture");
  CHECK(workflow.monitors[6].name == "performance");
  CHECK(workflow.monitors[7].name == "sound");
  // The model-free intent monitor the default run enables (docs/intent.md), listed off.
  CHECK(workflow.monitors[8].name == "observed_progress");
  CHECK_FALSE(workflow.monitors[8].enabled);
  CHECK(workflow.monitors[8].step_states);
  REQUIRE(workflow.decision_engine);
  CHECK(workflow.decision_engine->plugin == "hybrid_bt");
  CHECK(workflow.decision_engine->mode == "hybrid");
  check_positions_reachable(task);
}

TEST_CASE("tea_preparation loads with six interventions over two parametric templates", "[task][tasks]") {
  const Task task = load_or_report(kTasks / "tea_preparation");
  std::vector<std::string> automatic;
  for (const Skill& skill : task.skills)
    if (skill.auto_dispatch()) automatic.push_back(skill.id);
  CHECK(automatic.size() == 6);
  const Skill* pick = task.find_skill("pick_and_place_item");
  REQUIRE(pick);
  CHECK(pick->parameter_kinds.at("item") == ParameterKind::object);
  CHECK(pick->parameter_kinds.at("destination") == ParameterKind::region);
  const Skill* bring = task.find_skill("bring_water_bottle");
  REQUIRE(bring);
  CHECK(bring->instance_of == std::optional<std::string>("pick_and_place_item"));
  CHECK(bring->program == pick->program);
  check_positions_reachable(task);
}

TEST_CASE("cuboid_sorting loads with either goal profile", "[task][tasks]") {
  const Task sorting = load_or_report(kTasks / "cuboid_sorting");
  REQUIRE(sorting.profile.goal);
  LoadOptions options;
  options.profile = "selective_retrieval";
  const Task retrieval = load_task(kTasks / "cuboid_sorting", options);
  REQUIRE(retrieval.profile.goal);
  CHECK(sorting.profile.goal->achieved.to_string() != retrieval.profile.goal->achieved.to_string());
  CHECK(sorting.skills.size() == retrieval.skills.size());
  check_positions_reachable(sorting);
}

TEST_CASE("DOT and read_task JSON describe the loaded task", "[task][tasks]") {
  const Task task = load_or_report(kTasks / "hand_layup");
  const std::string dot = dag_to_dot(task);
  CHECK(dot.rfind("digraph \"hand_layup\" {", 0) == 0);
  std::size_t clusters = 0;
  for (std::size_t at = dot.find("subgraph cluster_"); at != std::string::npos; at = dot.find("subgraph cluster_", at + 1)) ++clusters;
  CHECK(clusters == 5);
  CHECK(dot.find("\"apply_resin_4\" -> \"consolidate_laminate\";") != std::string::npos);
  CHECK(dag_to_dot(task) == dot);  // deterministic

  const nlohmann::json read = to_read_task_json(task);
  for (const char* key : {"name", "task_dir", "dag", "profile", "state_schema", "skills", "scene", "named_positions"})
    CHECK(read.contains(key));
  CHECK(read["dag"]["nodes"].size() == 18);
  CHECK(std::filesystem::path(read["task_dir"].get<std::string>()).is_absolute());
}

TEST_CASE("initial fields cover variables, scene objects, robot status and steps", "[task][tasks]") {
  const Task task = load_or_report(kTasks / "hand_layup");
  const auto fields = task.initial_fields();
  CHECK(std::get<std::string>(fields.at("resin_bottle.location")) == "storage_area");
  CHECK(std::get<std::string>(fields.at("robot.status")) == "idle");
  CHECK(std::get<std::string>(fields.at("steps.task_complete")) == "pending");
  CHECK(std::get<bool>(fields.at("resin_added")) == false);
  CHECK(std::get<std::int64_t>(fields.at("layers_placed")) == 0);
  CHECK(task.field_type("steps.add_resin")->allowed.size() == 3);
  CHECK_FALSE(task.field_type("steps.nonexistent"));
  CHECK_FALSE(task.field_type("resin_bottle.colour"));
  const auto order = task.dag.topological_order();
  REQUIRE(order.size() == 18);
  CHECK(order.front() == "start");
  CHECK(order.back() == "task_complete");
}

TEST_CASE("every skill program of every task parses in the robot-program language", "[task][tasks][programs]") {
  for (const char* name : {"hand_layup", "tea_preparation", "cuboid_sorting"}) {
    const Task task = load_or_report(kTasks / name);
    const auto positions = aura::action::NamedPositions::load(task.files.named_positions);
    for (const Skill& skill : task.skills) {
      if (!skill.program) continue;
      aura::action::ParseOptions options;
      options.positions = &positions;
      const bool is_template = !skill.parameter_kinds.empty() && !skill.instance_of;
      if (is_template) {
        options.parameters = std::nullopt;  // template check: tokens stay unresolved
      } else {
        std::map<std::string, std::string> parameters;
        for (const auto& [key, value] : skill.parameters) parameters.emplace(key, format_value(value));
        options.parameters = parameters;
      }
      const auto result = aura::action::load_program(task.dir / *skill.program, options);
      std::string diagnostics;
      for (const auto& d : result.diagnostics) diagnostics += d.to_string() + "\n";
      INFO(name << ": " << skill.id << "\n" << diagnostics);
      CHECK(result.ok());
    }
  }
}

TEST_CASE("a task reloads from the host's read_task description, overrides included", "[task][tasks]") {
  aura::task::LoadOptions options;
  options.overrides = {"workflow_config.monitors.perception.enabled=false"};
  const Task original = load_task(kTasks / "hand_layup", options);
  nlohmann::json described = aura::task::to_read_task_json(original);
  described["overrides"] = options.overrides;  // as the runtime's read_task adds them
  const Task again = aura::task::load_task_from_read_task(described.dump());
  CHECK(again.skills.size() == original.skills.size());
  CHECK(again.dir == original.dir);
  bool perception_disabled = false;
  for (const auto& use : again.profile.workflow.monitors)
    if (use.name == "perception") perception_disabled = !use.enabled;
  CHECK(perception_disabled);  // the override came along
  CHECK_THROWS_WITH(aura::task::load_task_from_read_task("{}"),
                    Catch::Contains("read_task: /task_dir: missing, expected the task folder"));
}

TEST_CASE("a dialogue default that is not a skill is refused, naming the skills", "[task][tasks]") {
  LoadOptions options;
  options.overrides = {"workflow_config.dialogue.on_timeout=fetch_coffee"};
  CHECK_THROWS_WITH(load_task(kTasks / "hand_layup", options),
                    Catch::Contains("/workflow_config/dialogue/on_timeout") && Catch::Contains("\"fetch_coffee\"") &&
                        Catch::Contains("expected \"wait\" or a skill id: ") && Catch::Contains("move_resin_to_workplace"));
  options.overrides = {"workflow_config.dialogue.on_timeout=return_roller_to_storage"};
  CHECK(load_task(kTasks / "hand_layup", options).profile.workflow.dialogue.on_timeout == "return_roller_to_storage");
}
