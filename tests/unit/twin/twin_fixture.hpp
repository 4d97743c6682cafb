// Shared by the twin tests: the shipped tasks and their twin.json.
#pragma once

#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "aura/task/loader.hpp"
#include "aura/twin/script.hpp"

namespace aura::test {

inline const task::Task& hand_layup() {
  static const task::Task task = task::load_task(std::string(AURA_SOURCE_DIR) + "/tasks/hand_layup");
  return task;
}

inline const twin::Script& hand_layup_script() {
  static const twin::Script script = twin::load_script(hand_layup());
  return script;
}

// The shipped twin.json as JSON, to edit in tests.
inline nlohmann::json hand_layup_script_json() {
  std::ifstream in(std::string(AURA_SOURCE_DIR) + "/tasks/hand_layup/twin.json");
  return nlohmann::json::parse(in);
}

inline const task::Task& tea_preparation() {
  static const task::Task task = task::load_task(std::string(AURA_SOURCE_DIR) + "/tasks/tea_preparation");
  return task;
}

inline nlohmann::json tea_script_json() {
  std::ifstream in(std::string(AURA_SOURCE_DIR) + "/tasks/tea_preparation/twin.json");
  return nlohmann::json::parse(in);
}

inline const task::Task& cuboid_sorting() {
  static const task::Task task = task::load_task(std::string(AURA_SOURCE_DIR) + "/tasks/cuboid_sorting");
  return task;
}

}  // namespace aura::test
