// Internal to aura_task: what every part of the task loader shares (loader.cpp and the
// load_*.cpp files). JSON members read without exceptions (a wrong type reads as absent:
// the schema has reported it), message pieces, {token} substitution in skill conditions,
// and parsing a condition against the task's fields with its problems as diagnostics.
#pragma once

#include <cstddef>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "aura/task/task.hpp"
#include "documents.hpp"

namespace aura::task::detail {

inline constexpr const char* kDagFile = "task_dag.json";
inline constexpr const char* kStateFile = "state_schema.json";
inline constexpr const char* kSkillsFile = "robot_skills.json";
inline constexpr const char* kSceneFile = "initial_scene.json";
inline constexpr const char* kPositionsFile = "named_positions.json";
inline constexpr const char* kProfileJson = "task_profile.json";

// The member `key` of an object; null when `object` is no object or lacks it.
const nlohmann::json* member(const nlohmann::json& object, const char* key);
std::string string_or(const nlohmann::json& object, const char* key, std::string fallback = {});
std::vector<std::string> strings_of(const nlohmann::json& object, const char* key);  // the string items
std::optional<double> number_of(const nlohmann::json& object, const char* key);

std::string quote_text(std::string_view text);  // as a JSON string; invalid UTF-8 replaced
// "a, b, c" (at most `limit` items, then how many in all); "(none)" when empty.
std::string join(const std::vector<std::string>& items, std::size_t limit = 16);

// The {name} parameter tokens of a text, in order (hand-written: std::regex recurses per
// character and is no place for untrusted, arbitrarily long input).
struct TokenAt {
  std::size_t begin = 0, end = 0;  // [begin, end) covers "{name}"
  std::string name;
};
std::vector<TokenAt> find_tokens(std::string_view text);
// `text` with every {name} of `values` replaced; other tokens stay as written.
std::string substitute(const std::string& text, const std::map<std::string, std::string>& values);

// A condition (map or expression string) parsed and, when `bind`, bound against the task's
// fields; every problem goes to `out` at `at` (map form: at the key). `ok` says whether it
// is clean.
Expression parse_condition_of(const Document& doc, const Task& task, const std::string& at, const nlohmann::json& value,
                              std::vector<Diagnostic>& out, bool* ok = nullptr, bool bind = true);

// Why `value` is not a valid argument of kind `kind` (nullopt = valid).
std::optional<std::string> parameter_problem(const Task& task, ParameterKind kind, const Value& value);

}  // namespace aura::task::detail
