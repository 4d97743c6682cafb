// Pointer, type and message helpers shared by the schema compiler and validator.
#include <cmath>

#include "schema_tree.hpp"

namespace aura::json::detail {

using nlohmann::json;

namespace {

// In declaration order for messages.
const std::pair<const char*, unsigned> kTypeNames[] = {
    {"null", kNull},     {"boolean", kBoolean}, {"object", kObject}, {"array", kArray},
    {"number", kNumber}, {"string", kString},   {"integer", kInteger},
};

}  // namespace

std::string json_quoted(std::string_view s) { return json(std::string(s)).dump(); }

std::string render_literal(const json& value) {
  std::string s = value.dump();
  if (s.size() > 60) s = s.substr(0, 57) + "...";
  return s;
}

std::string format_number(double v) {
  if (std::isfinite(v) && v == std::floor(v) && std::fabs(v) < 1e15) {
    return std::to_string(static_cast<long long>(v));
  }
  return json(v).dump();
}

std::size_t utf8_length(const std::string& s) {
  std::size_t n = 0;
  for (unsigned char c : s) {
    if ((c & 0xC0) != 0x80) ++n;
  }
  return n;
}

std::optional<unsigned> type_bit_of(std::string_view name) {
  for (const auto& [type_name, bit] : kTypeNames) {
    if (name == type_name) return bit;
  }
  return std::nullopt;
}

bool is_integral(const json& v) {
  if (v.is_number_integer() || v.is_number_unsigned()) return true;
  if (v.is_number_float()) {
    const double d = v.get<double>();
    return std::isfinite(d) && d == std::floor(d);
  }
  return false;
}

bool type_matches(unsigned mask, const json& v) {
  switch (v.type()) {
    case json::value_t::null:
      return mask & kNull;
    case json::value_t::boolean:
      return mask & kBoolean;
    case json::value_t::object:
      return mask & kObject;
    case json::value_t::array:
      return mask & kArray;
    case json::value_t::string:
      return mask & kString;
    case json::value_t::number_integer:
    case json::value_t::number_unsigned:
    case json::value_t::number_float:
      return (mask & kNumber) || ((mask & kInteger) && is_integral(v));
    default:
      return false;
  }
}

std::string describe_types(unsigned mask) {
  std::vector<std::string> names;
  for (const auto& [name, bit] : kTypeNames) {
    if (mask & bit) names.emplace_back(name);
  }
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i > 0) out += (i + 1 == names.size()) ? " or " : ", ";
    out += names[i];
  }
  return out;
}

}  // namespace aura::json::detail
