#include "aura/json/diagnostic.hpp"

#include <cstdint>

#include <nlohmann/json.hpp>

namespace aura {

namespace {

// Length of the well-formed UTF-8 sequence at text[i] (no overlongs, no surrogates, at most
// U+10FFFF), or 0 when the byte there starts none.
std::size_t utf8_sequence(std::string_view text, std::size_t i) {
  const auto c = static_cast<unsigned char>(text[i]);
  const std::size_t length = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xE ? 3 : (c >> 3) == 0x1E ? 4 : 0;
  if (length == 0 || i + length > text.size()) return 0;
  std::uint32_t code = length == 1 ? c : length == 2 ? (c & 0x1Fu) : length == 3 ? (c & 0x0Fu) : (c & 0x07u);
  for (std::size_t k = 1; k < length; ++k) {
    const auto next = static_cast<unsigned char>(text[i + k]);
    if ((next >> 6) != 0x2) return 0;
    code = (code << 6) | (next & 0x3Fu);
  }
  if ((length == 2 && code < 0x80) || (length == 3 && code < 0x800) || (length == 4 && (code < 0x10000 || code > 0x10FFFF)) ||
      (code >= 0xD800 && code <= 0xDFFF))
    return 0;
  return length;
}

}  // namespace

std::string printable_text(std::string_view text) {
  static constexpr char kHex[] = "0123456789ABCDEF";
  std::string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size();) {
    const auto c = static_cast<unsigned char>(text[i]);
    const std::size_t length = utf8_sequence(text, i);
    if (length == 0 || c == 0x00 || c == 0x1B || c == 0x7F) {
      out += "\\x";
      out += kHex[c >> 4];
      out += kHex[c & 0xF];
      ++i;
      continue;
    }
    out.append(text.substr(i, length));
    i += length;
  }
  return out;
}

std::string Diagnostic::to_string() const {
  std::string out = file.empty() ? std::string("<input>") : printable_text(file);
  if (line > 0) {
    out += ':' + std::to_string(line);
    if (column > 0) out += ':' + std::to_string(column);
  }
  out += ": ";
  if (!pointer.empty()) {
    out += printable_text(pointer);
    out += ": ";
  }
  out += printable_text(message);
  return out;
}

std::string join_diagnostics(const std::vector<Diagnostic>& diagnostics, std::string_view indent) {
  std::string out;
  for (const auto& d : diagnostics) {
    if (!out.empty()) out += '\n';
    out.append(indent);
    out += d.to_string();
  }
  return out;
}

std::string describe_json(const nlohmann::json& value, JsonWords words) {
  using type = nlohmann::json::value_t;
  const bool schema = words == JsonWords::schema;
  switch (value.type()) {
    case type::null: return "null";
    case type::boolean: return std::string("boolean ") + (value.get<bool>() ? "true" : "false");
    case type::number_integer:
    case type::number_unsigned: return (schema ? "integer " : "number ") + value.dump();
    case type::number_float: return "number " + value.dump();
    case type::string: {
      const auto& text = value.get_ref<const std::string&>();
      constexpr std::size_t kMax = 60;
      std::size_t cut = text.size() <= kMax ? text.size() : kMax;
      while (cut < text.size() && cut > 0 && (static_cast<unsigned char>(text[cut]) & 0xC0) == 0x80) --cut;
      const nlohmann::json shown = text.substr(0, cut);
      return "string " + shown.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + (cut < text.size() ? "..." : "");
    }
    case type::array: return schema ? "array" : "an array";
    case type::object: return schema ? "object" : "an object";
    default: return "a value of unsupported type";
  }
}

namespace {

// What one error report may hold (docs/configuration.md, "Limits"): a 200,000-node DAG once
// gave 200,015 error lines and a 2,000,000-character expression was echoed whole in one.
constexpr std::size_t kMaxDiagnostics = 100;          // then "... and N more problems"
constexpr std::size_t kMaxDiagnosticMessage = 1000;   // bytes; then "... (N characters in all)"

// `text` cut to at most `max` bytes on a UTF-8 boundary, saying how long it was.
void cap_message(std::string& text, std::size_t max) {
  if (text.size() <= max) return;
  std::size_t cut = max;
  while (cut > 0 && (static_cast<unsigned char>(text[cut]) & 0xC0) == 0x80) --cut;
  const std::size_t total = text.size();
  text.resize(cut);
  text += "... (" + std::to_string(total) + " characters in all)";
}

std::vector<Diagnostic> capped(std::vector<Diagnostic> diagnostics) {
  for (auto& d : diagnostics) {
    cap_message(d.message, kMaxDiagnosticMessage);
    cap_message(d.pointer, kMaxDiagnosticMessage);
  }
  if (diagnostics.size() > kMaxDiagnostics) {
    const std::size_t more = diagnostics.size() - kMaxDiagnostics;
    const std::string file = diagnostics[kMaxDiagnostics].file;
    diagnostics.resize(kMaxDiagnostics);
    diagnostics.push_back({file, "", 0, 0, "... and " + std::to_string(more) + " more problems (the first " +
                                                std::to_string(kMaxDiagnostics) + " are shown)"});
  }
  return diagnostics;
}

}  // namespace

// A report keeps at most kMaxDiagnostics entries, each message at most kMaxDiagnosticMessage
// bytes, and one last entry saying how many more there were.
DiagnosticError::DiagnosticError(std::vector<Diagnostic> diagnostics)
    : std::runtime_error(join_diagnostics(capped(diagnostics))), diagnostics_(capped(std::move(diagnostics))) {}

}  // namespace aura
