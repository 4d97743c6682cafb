// expert_fields.hpp -- what of a twin's task the expert robot produces, read from twin.json
// itself (not from the episode filter under test): the steps done by a skill ("by_skill")
// and the variables those steps set, plus robot_status. The no-leak tests check that none
// of it reaches what an engine or a model sees.
#pragma once

#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include <nlohmann/json.hpp>

namespace aura::test {

struct ExpertFields {
  std::set<std::string> steps;
  std::set<std::string> variables{"robot_status"};
};

inline ExpertFields expert_fields(const std::filesystem::path& twin_json) {
  std::ifstream in(twin_json);
  const nlohmann::json twin = nlohmann::json::parse(in);
  ExpertFields out;
  for (const auto& [id, step] : twin["steps"].items()) {
    if (!step.contains("by_skill")) continue;
    out.steps.insert(id);
    const nlohmann::json state = step.value("state", nlohmann::json::object());  // outlives the loop
    for (const auto& [name, value] : state.items()) out.variables.insert(name);
  }
  return out;
}

}  // namespace aura::test
