// Internal to aura_task: reading the task's files into JSON (JSON directly, YAML through
// yaml-cpp with a pointer -> line:column map) and pointer helpers for diagnostics.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "aura/json/diagnostic.hpp"

namespace aura::task::detail {

// One file read into JSON. `positions` is filled for YAML (JSON pointer -> 1-based
// line/column) so diagnostics about a YAML file can name a line.
struct Document {
  std::string file;  // as shown in diagnostics
  nlohmann::json json;
  std::map<std::string, std::pair<int, int>> positions;
  bool yaml = false;

  Diagnostic at(const std::string& pointer, std::string message) const;
};

// Parses JSON text; syntax errors become one diagnostic with line:column.
std::optional<Document> parse_json_document(std::string_view text, const std::string& file,
                                            std::vector<Diagnostic>& out);
// Parses YAML text into JSON (plain scalars typed as YAML 1.2 core: true/false, null, ints,
// floats; quoted scalars stay strings); errors carry line:column.
std::optional<Document> parse_yaml_document(std::string_view text, const std::string& file,
                                            std::vector<Diagnostic>& out);

std::string child(const std::string& pointer, std::string_view key);
std::string child(const std::string& pointer, std::size_t index);

}  // namespace aura::task::detail
