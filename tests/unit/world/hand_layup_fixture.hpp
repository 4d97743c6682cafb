// A WorldSpec shaped like the paper's hand-layup task (§4.3.1): 18 DAG nodes over five
// phases, 15 state variables, two regions, twelve objects, a human and a robot. Shared by
// the world model's unit tests, property test and benchmark.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "aura/world/evidence.hpp"
#include "aura/world/world_spec.hpp"

namespace aura::world::testing {

inline TypeSpec type_of(FieldType type, std::vector<std::string> values = {}) {
  TypeSpec spec;
  spec.type = type;
  spec.values = std::move(values);
  return spec;
}

inline TypeSpec bounded(FieldType type, double minimum, double maximum) {
  TypeSpec spec;
  spec.type = type;
  spec.minimum = minimum;
  spec.maximum = maximum;
  return spec;
}

inline std::vector<std::string> hand_layup_phases() {
  return {"resin_preparation", "layup", "consolidation", "cleanup", "done"};
}

inline WorldSpec hand_layup_spec() {
  WorldSpec spec;
  spec.task = "hand_layup";
  spec.variables = {
      {"current_phase", type_of(FieldType::enumeration, hand_layup_phases()), Value::string("resin_preparation")},
      {"current_action", type_of(FieldType::string), Value::string("")},
      {"layers_placed", bounded(FieldType::integer, 0, 4), Value::integer(0)},
      {"layers_resined", bounded(FieldType::integer, 0, 4), Value::integer(0)},
      {"resin_added", type_of(FieldType::boolean), Value::boolean(false)},
      {"hardener_added", type_of(FieldType::boolean), Value::boolean(false)},
      {"mixture_mixed", type_of(FieldType::boolean), Value::boolean(false)},
      {"consolidated", type_of(FieldType::boolean), Value::boolean(false)},
      {"ppe_compliant", type_of(FieldType::boolean), Value::unknown()},
      {"predicted_next_action", type_of(FieldType::string), Value::string("")},
      {"predicted_next_action_confidence", bounded(FieldType::number, 0, 1), Value::number(0)},
      {"cup_on_scale", type_of(FieldType::boolean), Value::boolean(false)},
      {"mixture_weight_g", bounded(FieldType::number, 0, 500), Value::number(0)},
      {"help_requested", type_of(FieldType::boolean), Value::boolean(false)},
      {"table_clean", type_of(FieldType::boolean), Value::boolean(true)},
  };
  spec.regions = {{"storage_area", "table", "storage table"}, {"workplace", "table", "layup bench"}};
  const std::vector<std::string> agents = {"human", "robot"};
  auto object = [&](std::string id, std::string cls, std::string location, nlohmann::json attributes) {
    ObjectSpec out{std::move(id), std::move(cls), std::move(location), {}};
    for (const auto& [name, value] : attributes.items()) out.attributes.push_back(attribute_from_json(name, value, agents));
    return out;
  };
  spec.objects = {
      object("resin_bottle", "bottle", "storage_area", {{"state", "closed"}, {"held_by", "none"}}),
      object("hardener_bottle", "bottle", "storage_area", {{"state", "closed"}, {"held_by", "none"}}),
      object("mixing_cup", "cup", "workplace", {{"held_by", "none"}, {"filled", false}}),
      object("brush_1", "brush", "workplace", {{"held_by", "none"}}),
      object("brush_2", "brush", "unknown", {{"held_by", "none"}}),
      object("roller", "roller", "storage_area", {{"held_by", "none"}}),
      object("weigh_scale", "scale", "workplace", {{"reading_g", 0.0}}),
      object("mold", "mold", "workplace", {{"prepared", true}}),
      object("fiberglass_sheet_1", "sheet", "workplace", {{"placed", false}}),
      object("fiberglass_sheet_2", "sheet", "workplace", {{"placed", false}}),
      object("fiberglass_sheet_3", "sheet", "workplace", {{"placed", false}}),
      object("fiberglass_sheet_4", "sheet", "workplace", {{"placed", false}}),
  };
  spec.agents = {{"human", "human", {}}, {"robot", "robot", {}}};
  spec.relations = {{"resin_bottle", "on", "storage_area"},
                    {"hardener_bottle", "on", "storage_area"},
                    {"mixing_cup", "on", "weigh_scale"},
                    {"roller", "needed_for", "mold"}};
  spec.steps = {{"start", "resin_preparation"},
                {"place_cup_on_scale", "resin_preparation"},
                {"add_resin", "resin_preparation"},
                {"add_hardener", "resin_preparation"},
                {"weigh_mixture", "resin_preparation"},
                {"mix", "resin_preparation"}};
  for (int layer = 1; layer <= 4; ++layer) {
    spec.steps.push_back({"place_sheet_" + std::to_string(layer), "layup"});
    spec.steps.push_back({"apply_resin_" + std::to_string(layer), "layup"});
  }
  spec.steps.push_back({"consolidate", "consolidation"});
  spec.steps.push_back({"return_resin", "cleanup"});
  spec.steps.push_back({"return_hardener", "cleanup"});
  spec.steps.push_back({"task_complete", "done"});
  spec.terminal_steps = {"task_complete"};
  spec.source_priority = {{"perception", 20}, {"intent", 10}, {"sound", 5}, {"operator", 100}};
  return spec;
}

inline Evidence evidence(std::string source, double t, nlohmann::json patch) {
  Evidence out;
  out.source = std::move(source);
  out.t = t;
  out.patch = std::move(patch);
  return out;
}

}  // namespace aura::world::testing
