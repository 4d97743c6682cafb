// aura/json/diagnostic.hpp -- one user-facing error about an input file.
//
// Every loader in the core reports problems as Diagnostics: which file, where in it (a
// JSON pointer, or line/column for text formats), what was found and what was expected.
// Loaders collect all of them in one pass and throw DiagnosticError only at the end, so
// a user sees every mistake in one run.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace aura {

struct Diagnostic {
  std::string file;     // path as the user gave it; empty when not about a file
  std::string pointer;  // JSON pointer ("/nodes/3/depends_on/0"); empty for text formats
  int line = 0;         // 1-based, 0 = unknown (text formats, YAML)
  int column = 0;       // 1-based, 0 = unknown
  std::string message;  // "found X, expected Y"

  // "file:line:column: message" or "file: /pointer: message".
  std::string to_string() const;
};

// Thrown by loaders with every diagnostic they collected (never empty).
class DiagnosticError : public std::runtime_error {
 public:
  explicit DiagnosticError(std::vector<Diagnostic> diagnostics);
  const std::vector<Diagnostic>& diagnostics() const { return diagnostics_; }

 private:
  std::vector<Diagnostic> diagnostics_;
};

}  // namespace aura
