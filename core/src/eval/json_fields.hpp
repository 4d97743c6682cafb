// Internal helpers of aura_eval: typed field reads that report a Diagnostic instead of
// throwing, so a loader can collect every problem of a file in one pass.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "aura/json/diagnostic.hpp"

namespace aura::eval {

// "string \"abc\"", "number 3", "null", "array", "object", ...
std::string json_kind(const nlohmann::json& value);

// Each returns false (and appends a Diagnostic at pointer/key) when the key is missing or
// has the wrong type. Numbers must be finite.
bool read_number(const nlohmann::json& object, const std::string& key, const std::string& file,
                 const std::string& pointer, double& value, std::vector<Diagnostic>& out, int line = 0);
bool read_string(const nlohmann::json& object, const std::string& key, const std::string& file,
                 const std::string& pointer, std::string& value, std::vector<Diagnostic>& out, int line = 0);

// Splits JSON Lines text; calls visit(line_number, parsed object) for each non-blank line and
// records a Diagnostic for lines that are not JSON objects.
void for_each_json_line(const std::string& text, const std::string& file, std::vector<Diagnostic>& out,
                        const std::function<void(int, const nlohmann::json&)>& visit);

}  // namespace aura::eval
