// Internal to aura_task: the JSON Schemas of the task files, embedded at build time from
// core/src/task/schemas/*.schema.json and compiled once.
#pragma once

#include <string_view>
#include <vector>

#include "aura/json/schema.hpp"
#include "aura/task/loader.hpp"

namespace aura::task::detail {

// file name ("task_dag.json") -> its schema text, in a fixed order.
const std::vector<TaskFileSchema>& schema_texts();
// The compiled schema for a task file name; throws std::logic_error for an unknown name.
const aura::json::Schema& compiled_schema(std::string_view file);

}  // namespace aura::task::detail
