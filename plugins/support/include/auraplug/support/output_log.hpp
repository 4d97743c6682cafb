// auraplug/support/output_log.hpp -- a plugin's JSON-lines log in the run's output folder
// (intent.jsonl and the like): opened, truncated, in start; closed in stop; one record a
// line, flushed, so a crash loses nothing written. Without a path (no output folder, or
// the config names no log) every call does nothing.
//
// THREAD: one instance is used from the plugin's calls, which the host serialises.
#pragma once

#include <filesystem>
#include <fstream>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

namespace aura::support {

class OutputLog {
 public:
  OutputLog(std::optional<std::filesystem::path> path, std::string who);

  // Creates the folder and truncates the file; throws sdk::Error(AURA_ERROR, "<who>: cannot
  // write <path>"). Opening an open log does nothing.
  void open();
  void close();
  bool is_open() const { return out_.is_open(); }
  // One line, flushed; nothing while closed.
  void write(const nlohmann::json& record);

 private:
  std::optional<std::filesystem::path> path_;
  std::string who_;
  std::ofstream out_;
};

}  // namespace aura::support
