// aura/json/text_file.hpp -- reading a file the user named, refusing what is not one.
//
// Task files, programs, CSVs and episodes are read through read_text_file(): the path must
// name a regular file (after following links) of at most `max_bytes`. A FIFO would block the
// reader forever and a link to /dev/zero would read gigabytes, so the file is opened
// non-blocking and checked with fstat() on the opened descriptor (no race between check and
// read) before one byte is read. The error says what the path is: "a FIFO, expected a
// regular file", "a directory, ...", "no such file", "N bytes, more than the limit of M".
#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "aura/json/diagnostic.hpp"

namespace aura::json {

inline constexpr std::size_t kMaxInputFileBytes = 16u << 20;  // 16 MiB, as ParseLimits::max_bytes

// The whole content of `path`; on failure appends one Diagnostic (file = path) and returns nullopt.
std::optional<std::string> read_text_file(const std::filesystem::path& path, std::vector<Diagnostic>& out,
                                          std::size_t max_bytes = kMaxInputFileBytes);

// The same, throwing DiagnosticError with the one Diagnostic.
std::string read_text_file_or_throw(const std::filesystem::path& path, std::size_t max_bytes = kMaxInputFileBytes);

}  // namespace aura::json
