// aura/json/diagnostic.hpp -- one user-facing error about an input file.
//
// Every loader in the core reports problems as Diagnostics: which file, where in it (a
// JSON pointer, or line/column for text formats), what was found and what was expected.
// Loaders collect all of them in one pass and throw DiagnosticError only at the end, so
// a user sees every mistake in one run.
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json_fwd.hpp>

namespace aura {

struct Diagnostic {
  std::string file;     // path as the user gave it; empty when not about a file
  std::string pointer;  // JSON pointer ("/nodes/3/depends_on/0"); empty for text formats
  int line = 0;         // 1-based, 0 = unknown (text formats, YAML)
  int column = 0;       // 1-based, 0 = unknown
  std::string message;  // "found X, expected Y"

  // "file:line:column: message" or "file: /pointer: message", through printable_text: a
  // name with invalid UTF-8 is shown escaped ("step_\xC3"), never cut or garbled.
  std::string to_string() const;
};

// `text` with every byte that is not part of well-formed UTF-8, and NUL, ESC and DEL, as
// \xHH; everything else as it is.
std::string printable_text(std::string_view text);

// Every diagnostic's to_string() on a line of its own, each after `indent`, the lines
// joined by '\n' (no trailing one). DiagnosticError::what() is join_diagnostics(d).
std::string join_diagnostics(const std::vector<Diagnostic>& diagnostics, std::string_view indent = {});

// How a message names a JSON value it found ("found <this>, expected ..."). Strings are
// quoted and cut after 60 bytes (at a character boundary) with "...".
//   prose:  null, boolean true, number 3, string "x", an array, an object
//   schema: the same, but integer 3 / number 2.5, and array / object bare, as the JSON
//           Schema type names its messages expect ("found integer 3, expected string").
enum class JsonWords { prose, schema };
std::string describe_json(const nlohmann::json& value, JsonWords words = JsonWords::prose);

// Thrown by loaders with every diagnostic they collected (never empty).
class DiagnosticError : public std::runtime_error {
 public:
  explicit DiagnosticError(std::vector<Diagnostic> diagnostics);
  const std::vector<Diagnostic>& diagnostics() const { return diagnostics_; }

 private:
  std::vector<Diagnostic> diagnostics_;
};

}  // namespace aura
