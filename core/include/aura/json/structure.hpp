// aura/json/structure.hpp -- what nlohmann accepts but a loader must refuse.
//
// nlohmann keeps the last of two equal object keys and has no bound on size, nesting or
// element count. check_structure() scans JSON text once, without building a document, and
// reports (as Diagnostics with JSON pointer, line and column):
//   - a duplicate key in one object, with both positions (a second "safety_rules": [] must
//     never silently replace the first);
//   - a NUL byte anywhere (nlohmann would stop there and accept "0\0<anything>" as 0);
//   - text longer than max_bytes, nesting deeper than max_depth, more than max_elements
//     values in the whole document.
// It stops at the first size/depth/count problem; duplicate keys are capped at
// kMaxReportedDuplicates, then one line says how many more there were. Text that is not
// JSON at all is left for the parser to report: the scan only looks at brackets, commas,
// colons and strings, so it never reads past the end and never recurses.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "aura/json/diagnostic.hpp"

namespace aura::json {

struct ParseLimits {
  std::size_t max_bytes = 16u << 20;      // 16 MiB: a task file is a few kB
  std::size_t max_depth = 128;            // nesting of objects and arrays
  std::size_t max_elements = 1'000'000;   // values (scalars, objects, arrays) in the document
};

inline constexpr std::size_t kMaxReportedDuplicates = 20;

// Every structural problem of `text` (read from `file`); empty when there is none.
std::vector<Diagnostic> check_structure(std::string_view text, const std::string& file, const ParseLimits& limits = {});

}  // namespace aura::json
