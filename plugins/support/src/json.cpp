#include "auraplug/support/json.hpp"

#include <string>
#include <utility>
#include <vector>

#include "aura/json/parse.hpp"

namespace aura::support {

nlohmann::json parse_or_throw(std::string_view text, std::string_view who, const std::string& what) {
  std::vector<Diagnostic> failure;
  if (auto parsed = json::parse_text(text, what, failure)) return std::move(*parsed);
  const Diagnostic& d = failure.front();
  std::string message(who);
  message.append(": ").append(what).append(" is not JSON: ");
  message.append(std::to_string(d.line)).append(":").append(std::to_string(d.column)).append(": ").append(d.message);
  throw sdk::Error(AURA_INVALID_ARGUMENT, message);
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
