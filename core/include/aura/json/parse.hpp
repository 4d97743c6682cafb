// aura/json/parse.hpp -- JSON text to a document, with every failure as one Diagnostic.
//
// nlohmann throws parse_error for bad syntax and out_of_range for a number literal that
// overflows a double ("1e999"). Every loader parses through these functions so both become
// a Diagnostic naming the file, the 1-based line and column, and what was expected; no
// caller can forget the second kind and let it escape as a crash. Before parsing, the text
// is checked against ParseLimits (size, depth, element count) and for duplicate object keys
// (aura/json/structure.hpp): nlohmann would keep the last of two equal keys silently.
#pragma once

#include <iterator>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "aura/json/diagnostic.hpp"
#include "aura/json/structure.hpp"

namespace aura::json {

// 1-based line and column of byte `offset` in `text` (clamped to the end of the text).
std::pair<int, int> line_column(std::string_view text, std::size_t offset);

// The Diagnostic for a failed nlohmann parse of `text` read from `file`.
Diagnostic parse_failure(const nlohmann::json::exception& error, std::string_view text, const std::string& file);

// Parses `text`; on failure appends one Diagnostic to `out` and returns nullopt.
template <class Json = nlohmann::json>
std::optional<Json> parse_text(std::string_view text, const std::string& file, std::vector<Diagnostic>& out,
                               const ParseLimits& limits = {}) {
  if (auto problems = check_structure(text, file, limits); !problems.empty()) {
    out.insert(out.end(), std::make_move_iterator(problems.begin()), std::make_move_iterator(problems.end()));
    return std::nullopt;
  }
  try {
    return Json::parse(text.begin(), text.end());
  } catch (const nlohmann::json::exception& error) {
    out.push_back(parse_failure(error, text, file));
    return std::nullopt;
  }
}

// Parses `text`; on failure throws DiagnosticError with one Diagnostic.
template <class Json = nlohmann::json>
Json parse_text_or_throw(std::string_view text, const std::string& file, const ParseLimits& limits = {}) {
  std::vector<Diagnostic> out;
  if (auto parsed = parse_text<Json>(text, file, out, limits)) return std::move(*parsed);
  throw DiagnosticError(std::move(out));
}

}  // namespace aura::json
