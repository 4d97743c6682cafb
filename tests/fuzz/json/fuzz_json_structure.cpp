// Fuzzes aura::json::parse_text under small limits. A finding is a crash, a sanitizer
// report, an exception, a refusal without a diagnostic, or an accepted document that breaks
// a limit (deeper than max_depth or with more values than max_elements) or that lost a
// duplicate key (the parsed document has fewer members than the text has keys). The
// refusal's text must be printable: printable_text() changes nothing in it a second time
// (no raw invalid UTF-8, NUL or ESC reaches a terminal), and escapes every NUL of the input.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "aura/json/parse.hpp"

namespace {

constexpr aura::json::ParseLimits kLimits{4096, 16, 256};

struct Shape {
  std::size_t depth = 0;
  std::size_t values = 0;
  std::size_t members = 0;
};

// Depth, value count and object-member count of `root`, without recursion.
Shape shape_of(const nlohmann::json& root) {
  Shape shape;
  std::vector<std::pair<const nlohmann::json*, std::size_t>> todo{{&root, 1}};
  while (!todo.empty()) {
    const auto [value, depth] = todo.back();
    todo.pop_back();
    ++shape.values;
    if (!value->is_structured()) continue;
    shape.depth = std::max(shape.depth, depth);
    if (value->is_object()) shape.members += value->size();
    for (const auto& child : *value) todo.emplace_back(&child, depth + 1);
  }
  return shape;
}

// Keys in the text: strings followed (after blanks) by ':'. Valid JSON only has ':' after keys.
std::size_t keys_in(std::string_view text) {
  std::size_t keys = 0;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] != '"') continue;
    for (++i; i < text.size() && text[i] != '"'; ++i)
      if (text[i] == '\\') ++i;
    std::size_t j = i + 1;
    while (j < text.size() && (text[j] == ' ' || text[j] == '\n' || text[j] == '\t' || text[j] == '\r')) ++j;
    if (j < text.size() && text[j] == ':') ++keys;
  }
  return keys;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  std::vector<aura::Diagnostic> out;
  const auto parsed = aura::json::parse_text(text, "fuzz.json", out, kLimits);
  const std::string printable = aura::printable_text(text);
  if (aura::printable_text(printable) != printable) __builtin_trap();  // idempotent: the output is clean
  if (printable.find('\0') != std::string::npos) __builtin_trap();
  if (!parsed) {
    if (out.empty()) __builtin_trap();  // a refusal always says why
    for (const auto& d : out) {
      const std::string line = d.to_string();
      if (aura::printable_text(line) != line) __builtin_trap();
    }
    return 0;
  }
  const Shape shape = shape_of(*parsed);
  if (shape.depth > kLimits.max_depth || shape.values > kLimits.max_elements) __builtin_trap();
  if (shape.members != keys_in(text)) __builtin_trap();  // a duplicate key was kept silently
  return 0;
}
