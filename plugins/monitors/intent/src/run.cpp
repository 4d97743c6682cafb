#include "aura/intent/run.hpp"

#include <stdexcept>

namespace aura::intent {

std::optional<std::filesystem::path> resolve_annotations(const std::string& value, const nlohmann::json& run,
                                                         const std::string& task_dir, const std::string& who) {
  if (value != "source") {
    std::filesystem::path p(value);
    return p.is_absolute() ? p : std::filesystem::path(task_dir) / p;
  }
  const nlohmann::json source = run.is_object() ? run.value("source", nlohmann::json()) : nlohmann::json();
  if (!source.is_object()) return std::nullopt;
  if (!source.contains("annotations") || !source["annotations"].is_string()) {
    const std::string kind = source.value("kind", ""), location = source.value("location", "");
    throw std::invalid_argument(who + ": config.annotations is \"source\", but the run's source " +
                                (location == kind ? kind : kind + " " + location) +
                                " has no annotations.json; run on an episode folder that has one, or set "
                                "config.annotations to a file (relative to the task folder)");
  }
  return std::filesystem::path(source["annotations"].get<std::string>());
}

}  // namespace aura::intent
