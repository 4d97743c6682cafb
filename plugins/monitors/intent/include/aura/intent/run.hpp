// aura/intent/run.hpp -- reading the run's facts (host->read_run's JSON) the intent and
// replay monitors share.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

namespace aura::intent {

// The annotations file named by `value` ("source": the run's source's, from read_run's
// JSON; else a file, relative to `task_dir`), or nullopt when the host runs no source
// (aura-host --check). Throws std::invalid_argument, prefixed with `who`, when the source
// has no annotations.
std::optional<std::filesystem::path> resolve_annotations(const std::string& value, const nlohmann::json& run,
                                                         const std::string& task_dir, const std::string& who);

}  // namespace aura::intent
