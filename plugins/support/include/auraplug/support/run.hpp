// auraplug/support/run.hpp -- the run's facts (host->read_run's JSON: task_dir,
// output_dir, source) as the in-tree plugins read them.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include <aura/plugin.hpp>
#include <nlohmann/json.hpp>

namespace aura::support {

// read_run's answer, or nullopt when the host predates ABI 1.1 and does not say. Throws
// sdk::Error(AURA_ERROR) naming `who` when the answer is not a JSON object.
std::optional<nlohmann::json> read_run_if_any(const sdk::Host& host, std::string_view who);

// The same for a plugin that needs the run: a host without read_run is
// sdk::Error(AURA_NOT_SUPPORTED) saying to upgrade aura-host.
nlohmann::json read_run(const sdk::Host& host, std::string_view who);

// The run's task folder when it says, else `fallback`.
std::string run_task_dir(const nlohmann::json& run, const std::string& fallback);

// <output_dir>/<name> when the run has an output folder and `name` is not empty.
std::optional<std::filesystem::path> output_file(const nlohmann::json& run, const std::string& name);

// The run's source folder (an episode: the folder, or a file's folder), or empty when the
// run names no source location.
std::filesystem::path source_dir(const nlohmann::json& run);

// The annotations file named by `value` ("source": the run's source's, from read_run's
// JSON; else a file, relative to `task_dir`), or nullopt when the host runs no source
// (aura-host --check). Throws std::invalid_argument, prefixed with `who`, when the source
// has no annotations.
std::optional<std::filesystem::path> resolve_annotations(const std::string& value, const nlohmann::json& run,
                                                         const std::string& task_dir, const std::string& who);

}  // namespace aura::support
