// The world model over a task::Task: the spec it builds, expressions evaluated against the
// live model, and a skill's effects applied as one atomic patch.
#include <catch2/catch.hpp>

#include <spdlog/spdlog.h>

#include "aura/world/task_adapter.hpp"

using namespace aura;
using namespace aura::world;
using nlohmann::json;

namespace {

task::Task small_task() {
  task::Task t;
  t.name = "hand_layup_mini";
  t.dag.task = t.name;
  t.dag.start = "start";
  t.dag.terminal = {"task_complete"};
  t.dag.phases = {{"resin_preparation", ""}, {"cleanup", ""}};
  t.dag.nodes = {{"start", "", "resin_preparation", {}, task::Assignee::human, {}},
                 {"add_resin", "", "resin_preparation", {"start"}, task::Assignee::human, {}},
                 {"return_resin", "", "cleanup", {"add_resin"}, task::Assignee::robot, {}},
                 {"task_complete", "", "cleanup", {"return_resin"}, task::Assignee::either, {}}};

  task::Variable resin_added{"resin_added", task::VariableType::boolean, "", {}, {}, {}, task::Value(false)};
  task::Variable layers{"layers_placed", task::VariableType::integer, "", {}, 0.0, 4.0, task::Value(std::int64_t{0})};
  task::Variable phase{"current_phase", task::VariableType::enumeration, "", {"resin_preparation", "cleanup"},
                       {}, {}, task::Value(std::string("resin_preparation"))};
  task::Variable ppe{"ppe_compliant", task::VariableType::boolean, "", {}, {}, {}, task::Value(true)};
  t.state.variables = {resin_added, layers, phase, ppe};

  t.scene.regions = {{"storage_area", "table", "", json::object()}, {"workplace", "table", "", json::object()}};
  task::Object bottle;
  bottle.id = "resin_bottle";
  bottle.object_class = "bottle";
  bottle.location = "storage_area";
  bottle.attributes = {{"state", task::Value(std::string("closed"))}, {"held_by", task::Value(std::string("none"))}};
  task::Object brush;
  brush.id = "brush";
  brush.object_class = "brush";
  brush.location = "unknown";
  t.scene.objects = {bottle, brush};
  t.scene.agents = {{"human", task::AgentKind::human, "", ""}, {"ur5", task::AgentKind::robot, "", "idle"}};
  t.scene.relations = {{"resin_bottle", "on", "storage_area"}};

  aura::task::PluginUse intent;
  intent.name = "intent";
  intent.priority = 30;
  t.profile.workflow.monitors = {intent};

  task::Skill move;
  move.id = "move_resin_to_workplace";
  move.preconditions = task::Expression::parse("resin_bottle.location == storage_area and resin_added == false");
  move.effects = {{"resin_bottle.location", task::Value(std::string("workplace"))},
                  {"steps.return_resin", task::Value(std::string("in_progress"))}};
  t.skills = {move};
  task::TaskFieldTypes types(t);
  for (auto& skill : t.skills) REQUIRE(skill.preconditions.bind(types).empty());
  return t;
}

}  // namespace

TEST_CASE("world_spec_from_task: fields typed as the task types them", "[world][task]") {
  task::Task t = small_task();
  WorldModel model(world_spec_from_task(t));
  const FieldTable& fields = model.fields();
  CHECK(fields.size() == t.initial_fields().size());
  for (const auto& [path, initial] : t.initial_fields()) {
    INFO(path);
    auto id = fields.find(path);
    REQUIRE(id);
    CHECK(model.value(*id) == from_task_value(initial));
  }
  CHECK(model.value("brush.location")->is_unknown());
  CHECK(model.value("robot.status") == Value::string("idle"));
  CHECK(fields[*fields.find("current_phase")].type.type == FieldType::enumeration);
  CHECK(fields[*fields.find("layers_placed")].type.maximum == 4.0);
  CHECK(model.spec().source_priority.at("intent") == 30);
  CHECK(model.relations().size() == 1);
  CHECK(model.snapshot()->json()["agents"]["ur5"]["kind"] == "robot");
}

TEST_CASE("WorldFieldResolver: preconditions follow the model", "[world][task]") {
  task::Task t = small_task();
  WorldModel model(world_spec_from_task(t));
  const task::Expression& precondition = t.skills[0].preconditions;
  CHECK(evaluate(precondition, model).holds);

  model.submit({"intent", 1.0, 1.0, false, 0, {{"state", {{"resin_added", true}}}}});
  model.commit_cycle(1, 1.0);
  CHECK_FALSE(evaluate(precondition, model).holds);

  model.submit({"intent", 2.0, 1.0, false, 0, {{"state", {{"resin_added", "unknown"}}}}});
  model.commit_cycle(2, 2.0);
  task::Evaluation undetermined = evaluate(precondition, model);
  CHECK_FALSE(undetermined.holds);
  CHECK(undetermined.unknown);

  // "unknown" is a location value in its own right.
  task::TaskFieldTypes types(t);
  task::Expression lost = task::Expression::parse("brush.location == unknown");
  REQUIRE(lost.bind(types).empty());
  CHECK(evaluate(lost, model).holds);

  task::Expression robot = task::Expression::parse("ur5.status == idle and steps.add_resin != completed");
  REQUIRE(robot.bind(types).empty());
  CHECK(evaluate(robot, model).holds);
  WorldFieldResolver resolver(model);
  CHECK(resolver.lookup("robot.status") == task::Value(std::string("idle")));
  CHECK_FALSE(resolver.lookup("resin_added"));
  CHECK_FALSE(resolver.lookup("no.such"));
}

TEST_CASE("skill_effects_evidence: effects apply atomically from skill:<id>", "[world][task]") {
  spdlog::set_level(spdlog::level::off);
  task::Task t = small_task();
  WorldModel model(world_spec_from_task(t));
  Evidence effects = skill_effects_evidence(model, t.skills[0], 5.0);
  CHECK(effects.source == "skill:move_resin_to_workplace");
  model.submit(effects);
  model.commit_cycle(1, 5.0);
  CHECK(model.value("resin_bottle.location") == Value::string("workplace"));
  CHECK(model.value("steps.return_resin") == Value::string("in_progress"));
  CHECK_FALSE(evaluate(t.skills[0].preconditions, model).holds);

  task::Skill bad = t.skills[0];
  bad.effects = {{"resin_bottle.location", task::Value(std::string("storage_area"))},
                 {"layers_placed", task::Value(std::int64_t{12})}};
  CHECK_FALSE(model.apply(skill_effects_evidence(model, bad, 6.0)).applied);
  CHECK(model.value("resin_bottle.location") == Value::string("workplace"));
  spdlog::set_level(spdlog::level::info);
}

TEST_CASE("fields_read_by_task: every field a rule, precondition or goal reads is watched", "[world][task]") {
  task::Task t = small_task();
  task::SafetyRule rule;
  rule.id = "ppe";
  rule.condition = task::Expression::parse("ppe_compliant == false");
  task::TaskFieldTypes types(t);
  REQUIRE(rule.condition.bind(types).empty());
  t.profile.safety_rules = {rule};
  task::ReactiveRule reactive;
  reactive.id = "layers";
  reactive.condition = task::Expression::parse("layers_placed >= 2");
  REQUIRE(reactive.condition.bind(types).empty());
  t.profile.reactive_rules = {reactive};
  const auto fields = fields_read_by_task(t);
  CHECK(fields == std::vector<std::string>{"layers_placed", "ppe_compliant", "resin_added", "resin_bottle.location"});
  const WorldSpec spec = world_spec_from_task(t);
  CHECK(spec.options.watched_fields == fields);
  // A change of the safety rule's variable alone now changes the digest.
  WorldModel model(spec);
  Evidence imu;
  imu.source = "imu";
  imu.t = 1.0;
  imu.patch = {{"state", {{"ppe_compliant", false}}}};
  model.submit(imu);
  CHECK(model.commit_cycle(1, 1.0).digest_changed);
}

TEST_CASE("world_spec_from_task: the variables' owners and the profile's field_owners", "[world][task][owners]") {
  spdlog::set_level(spdlog::level::off);
  task::Task t = small_task();
  t.state.variables[0].owners = {"imu"};  // variables are in the order given: resin_added
  t.profile.field_owners = {{"resin_bottle.location", {"intent"}}};
  const WorldSpec spec = world_spec_from_task(t);
  CHECK(spec.field_owners == std::map<std::string, std::vector<std::string>>{
                                 {"resin_added", {"imu"}}, {"resin_bottle.location", {"intent"}}});
  WorldModel model(spec);
  CHECK(model.fields()[*model.fields().find("resin_added")].owners == std::vector<std::string>{"imu"});

  const SubmitResult submitted = model.submit(
      {"intent", 1.0, 1.0, false, 0, {{"state", {{"resin_added", true}}}, {"objects", {{"resin_bottle", {{"location", "workplace"}}}}}}});
  REQUIRE(submitted.not_owned.size() == 1);
  CHECK(submitted.not_owned[0].field == "resin_added");
  model.commit_cycle(1, 1.0);
  CHECK(model.value("resin_added") == Value::boolean(false));
  CHECK(model.value("resin_bottle.location") == Value::string("workplace"));

  // A skill's effects are the host's own: they may write an owned field.
  CHECK(model.apply(skill_effects_evidence(model, t.skills[0], 2.0)).rejections.empty());
  spdlog::set_level(spdlog::level::info);
}
