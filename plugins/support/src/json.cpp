#include "auraplug/support/json.hpp"

#include "aura/json/parse.hpp"

namespace aura::support {

nlohmann::json parse_or_throw(std::string_view text, std::string_view who, const std::string& what) {
  try {
    return json::parse_text_or_throw(text, what);
  } catch (const DiagnosticError& e) {
    throw sdk::Error(AURA_INVALID_ARGUMENT, prefixed(who, e));
  }
}

nlohmann::json parse_object_or_throw(std::string_view text, std::string_view who, const std::string& what) {
  nlohmann::json value = parse_or_throw(text, who, what);
  if (!value.is_object())
    throw sdk::Error(AURA_INVALID_ARGUMENT,
                     std::string(who) + ": " + what + ": found " + value.type_name() + ", expected a JSON object");
  return value;
}

std::string prefixed(std::string_view who, const DiagnosticError& error) {
  std::string out;
  for (const auto& d : error.diagnostics()) {
    if (!out.empty()) out += '\n';
    out.append(who).append(": ").append(d.to_string());
  }
  return out;
}

}  // namespace aura::support
