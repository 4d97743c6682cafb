// The world model over the shipped tasks/hand_layup, loaded by the task loader: every
// field typed, every skill's effects accepted as one patch, every expression evaluable.
#include <catch2/catch.hpp>

#include "aura/task/loader.hpp"
#include "aura/world/task_adapter.hpp"

using namespace aura;
using namespace aura::world;

namespace {

const task::Task& hand_layup() {
  static const task::Task loaded = task::load_task(std::string(AURA_SOURCE_DIR) + "/tasks/hand_layup");
  return loaded;
}

}  // namespace

TEST_CASE("hand_layup: the model holds every field of the task, initialised", "[world][hand_layup]") {
  const task::Task& t = hand_layup();
  WorldModel model(world_spec_from_task(t));
  CHECK(model.fields().size() == t.initial_fields().size());
  for (const auto& [path, initial] : t.initial_fields()) {
    INFO(path);
    REQUIRE(model.value(path));
    CHECK(*model.value(path) == from_task_value(initial));
  }
  const auto& snapshot = model.snapshot()->json();
  CHECK(snapshot["steps"].size() == t.dag.nodes.size());
  CHECK(snapshot["objects"].size() == t.scene.objects.size());
  CHECK(snapshot["state"].size() == t.state.variables.size());
  CHECK(snapshot["relations"].size() == t.scene.relations.size());
  for (const auto& monitor : t.profile.workflow.monitors) {
    CHECK(model.spec().source_priority.at(monitor.name) == monitor.priority);
  }
}

TEST_CASE("hand_layup: each skill's effects apply as one accepted patch", "[world][hand_layup]") {
  const task::Task& t = hand_layup();
  for (const auto& skill : t.skills) {
    INFO(skill.id);
    WorldModel model(world_spec_from_task(t));
    ApplyResult result = model.apply(skill_effects_evidence(model, skill, 1.0));
    CHECK(result.rejections.empty());
    CHECK(result.applied);
    for (const auto& effect : skill.effects) {
      if (effect.field.rfind("steps.", 0) == 0) continue;  // advance-only; may already be past
      CHECK(*model.value(effect.field) == from_task_value(effect.value));
    }
  }
}

TEST_CASE("hand_layup: preconditions and safety rules evaluate against the model", "[world][hand_layup]") {
  const task::Task& t = hand_layup();
  WorldModel model(world_spec_from_task(t));
  for (const auto& skill : t.skills) {
    INFO(skill.id);
    task::Evaluation evaluation = evaluate(skill.preconditions, model);
    for (const auto& fact : evaluation.facts) CHECK(model.fields().find(fact.field));
  }
  const task::SafetyRule* ppe = nullptr;
  const task::SafetyRule* fault = nullptr;
  for (const auto& rule : t.profile.safety_rules) {
    if (rule.id == "ppe_missing") ppe = &rule;
    if (rule.id == "robot_fault") fault = &rule;
  }
  REQUIRE(ppe);
  REQUIRE(fault);
  CHECK_FALSE(evaluate(fault->condition, model).holds);
  model.submit({"runtime", 1.0, 1.0, false, 0, {{"robot", {{"status", "error"}}}, {"state", {{"ppe_compliant", false}}}}});
  model.commit_cycle(1, 1.0);
  CHECK(evaluate(fault->condition, model).holds);
  CHECK(evaluate(ppe->condition, model).holds);
}
