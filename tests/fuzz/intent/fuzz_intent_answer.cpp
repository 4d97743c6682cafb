// Fuzzes the intent answer validator: any JSON answer (against a small task with a diamond
// DAG and one variable of each type) is checked without a crash or an exception, and what
// it accepts keeps the invariants the world model relies on: every step has a valid status,
// evidence names only known steps and variables with values of their type, no step in the
// evidence is completed while a dependency is pending, and a refused answer changes nothing.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include <nlohmann/json.hpp>

#include "auraplug/intent/answer.hpp"

namespace {

const aura::support::TaskModel& task() {
  static const aura::support::TaskModel model = aura::support::TaskModel::from_read_task(nlohmann::json::parse(R"({
    "name": "fuzz", "task_dir": "/nonexistent",
    "dag": {"nodes": [{"id": "a", "depends_on": []}, {"id": "b", "depends_on": ["a"]},
                      {"id": "c", "depends_on": ["a"]}, {"id": "d", "depends_on": ["b", "c"]}]},
    "state_schema": {"variables": {
      "flag": {"type": "boolean", "default": false},
      "count": {"type": "integer", "minimum": 0, "maximum": 4, "default": 0},
      "level": {"type": "number", "minimum": 0, "maximum": 1, "default": 0.0},
      "note": {"type": "string", "default": ""},
      "phase": {"type": "enum", "values": ["x", "y"], "default": "x"},
      "predicted_next_action": {"type": "enum", "values": ["none", "a", "b", "c", "d"], "default": "none"},
      "predicted_next_action_confidence": {"type": "number", "minimum": 0, "maximum": 1, "default": 0.0}}}})"));
  return model;
}

void check(bool ok) {
  if (!ok) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  nlohmann::json answer;
  try {
    answer = nlohmann::json::parse(std::string_view(reinterpret_cast<const char*>(data), size));
  } catch (const nlohmann::json::exception&) {
    return 0;  // not JSON: the plugin reports it before validation
  }
  aura::intent::Belief previous = aura::intent::Belief::initial(task());
  previous.steps["a"] = "completed";
  const auto v = aura::intent::validate_answer(answer, task(), previous);

  check(v.belief.steps.size() == task().steps.size());
  for (const auto& [id, status] : v.belief.steps) check(task().step(id) && aura::support::is_status(status));
  if (v.refused) {
    check(v.evidence.empty());
    check(v.belief.to_json() == previous.to_json());
    return 0;
  }
  if (auto steps = v.evidence.find("steps"); steps != v.evidence.end()) {
    for (const auto& [id, status] : steps->items()) {
      const auto* step = task().step(id);
      check(step && status.is_string() && aura::support::is_status(status.get<std::string>()));
      if (status == "completed")
        for (const auto& dep : step->depends_on) check(v.belief.steps.at(dep) != "pending");
    }
  }
  if (auto state = v.evidence.find("state"); state != v.evidence.end())
    for (const auto& [name, value] : state->items()) check(task().check_value(name, value).empty());
  if (auto c = v.evidence.find("confidence"); c != v.evidence.end())
    check(c->is_number() && c->get<double>() >= 0 && c->get<double>() <= 1);
  check(v.belief.confidence >= 0 && v.belief.confidence <= 1);
  return 0;
}
