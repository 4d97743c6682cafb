#include "aura/json/parse.hpp"

#include <algorithm>

namespace aura::json {

std::pair<int, int> line_column(std::string_view text, std::size_t offset) {
  int line = 1;
  int column = 1;
  for (std::size_t i = 0; i < std::min(offset, text.size()); ++i) {
    if (text[i] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
  return {line, column};
}

namespace {

// nlohmann's text is "[json.exception.<kind>.<id>] <detail>", and a parse_error's detail
// starts "parse error at line L, column C: "; keep only what the user needs.
std::string detail_of(const nlohmann::json::exception& error) {
  std::string what = error.what();
  if (const auto bracket = what.find("] "); bracket != std::string::npos) what = what.substr(bracket + 2);
  if (what.rfind("parse error", 0) == 0)
    if (const auto colon = what.find(": "); colon != std::string::npos) what = what.substr(colon + 2);
  return what;
}

}  // namespace

Diagnostic parse_failure(const nlohmann::json::exception& error, std::string_view text, const std::string& file) {
  Diagnostic d{file, "", 0, 0, "invalid JSON: " + detail_of(error)};
  if (const auto* syntax = dynamic_cast<const nlohmann::json::parse_error*>(&error)) {
    // byte is 1-based: the offset just past the offending character.
    std::tie(d.line, d.column) = line_column(text, syntax->byte == 0 ? 0 : syntax->byte - 1);
    return d;
  }
  // out_of_range 406: "number overflow parsing '1e999'"; locate the literal it quotes.
  const std::string& message = d.message;
  const auto open = message.find('\'');
  const auto close = message.rfind('\'');
  if (open != std::string::npos && close > open) {
    if (const auto at = text.find(message.substr(open + 1, close - open - 1)); at != std::string_view::npos)
      std::tie(d.line, d.column) = line_column(text, at);
    d.message += ", expected a finite number";
  }
  return d;
}

}  // namespace aura::json
