#include "auraplug/support/run.hpp"

#include <stdexcept>

namespace aura::support {

std::optional<nlohmann::json> read_run_if_any(const sdk::Host& host, std::string_view who) {
  const std::optional<std::string> text = host.read_run();
  if (!text) return std::nullopt;
  nlohmann::json run = nlohmann::json::parse(*text, nullptr, /*allow_exceptions=*/false);
  if (!run.is_object()) throw sdk::Error(AURA_ERROR, std::string(who) + ": read_run's answer is not a JSON object");
  return run;
}

nlohmann::json read_run(const sdk::Host& host, std::string_view who) {
  std::optional<nlohmann::json> run = read_run_if_any(host, who);
  if (!run)
    throw sdk::Error(AURA_NOT_SUPPORTED, std::string(who) +
                                             ": this host does not describe the run (read_run needs AURA ABI 1.1); "
                                             "upgrade aura-host");
  return std::move(*run);
}

std::string run_task_dir(const nlohmann::json& run, const std::string& fallback) {
  const auto dir = run.find("task_dir");
  return dir != run.end() && dir->is_string() ? dir->get<std::string>() : fallback;
}

std::optional<std::filesystem::path> output_file(const nlohmann::json& run, const std::string& name) {
  const auto dir = run.find("output_dir");
  if (name.empty() || dir == run.end() || !dir->is_string()) return std::nullopt;
  return std::filesystem::path(dir->get<std::string>()) / name;
}

std::filesystem::path source_dir(const nlohmann::json& run) {
  const auto source = run.find("source");
  if (source == run.end() || !source->is_object()) return {};
  const auto location = source->find("location");
  if (location == source->end() || !location->is_string()) return {};
  const std::filesystem::path path = location->get<std::string>();
  return std::filesystem::is_directory(path) ? path : path.parent_path();
}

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

}  // namespace aura::support
