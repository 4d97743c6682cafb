// Fuzzes aura::json::Schema: the input, parsed under small limits, is [schema, instance]
// (any other document is both the schema and the instance). A finding is a crash, a
// sanitizer report, an exception other than compile()'s std::invalid_argument, a refusal
// that does not start with "schema <pointer>: ", or an error whose pointer is not a
// location in the instance.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "aura/json/parse.hpp"
#include "aura/json/schema.hpp"

namespace {

constexpr aura::json::ParseLimits kLimits{4096, 16, 256};

bool refusal_shape_ok(const std::string& what) {
  if (what.rfind("schema (root): ", 0) == 0) return true;
  if (what.rfind("schema /", 0) != 0) return false;
  return what.find(": ", 8) != std::string::npos;
}

bool is_location(const nlohmann::json& instance, const std::string& pointer) {
  try {
    return instance.contains(nlohmann::json::json_pointer(pointer));
  } catch (const nlohmann::json::exception&) {
    return false;
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  std::vector<aura::Diagnostic> diagnostics;
  const auto parsed = aura::json::parse_text(text, "fuzz.json", diagnostics, kLimits);
  if (!parsed) return 0;
  const bool pair = parsed->is_array() && parsed->size() == 2;
  const nlohmann::json& schema_doc = pair ? (*parsed)[0] : *parsed;
  const nlohmann::json& instance = pair ? (*parsed)[1] : *parsed;
  std::optional<aura::json::Schema> schema;
  try {
    schema.emplace(aura::json::Schema::compile(schema_doc));
  } catch (const std::invalid_argument& e) {
    if (!refusal_shape_ok(e.what())) __builtin_trap();
    return 0;
  }
  for (const auto& error : schema->validate(instance)) {
    if (error.message.empty() || !is_location(instance, error.pointer)) __builtin_trap();
  }
  return 0;
}
