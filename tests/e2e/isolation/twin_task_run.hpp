// twin_task_run.hpp -- the isolation e2e tests' run: a copy of tasks/hand_layup (without
// its episodes) with its workflow_config edited, run as the default run on the twin
// (twin:fps=2) with the real plugins and the fixture plugins on the search path.
#pragma once

#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "aura/host/host_run.hpp"

namespace aura::test {

// <dir>/task: hand_layup without its episodes, `edit` applied to its workflow_config.
template <class Edit>
std::filesystem::path task_with(const std::filesystem::path& dir, Edit edit) {
  namespace fs = std::filesystem;
  const fs::path source = fs::path(AURA_SOURCE_DIR) / "tasks/hand_layup";
  const fs::path task = dir / "task";
  fs::create_directories(task);
  for (const auto& e : fs::directory_iterator(source)) {
    if (e.path().filename() == "episodes") continue;
    fs::copy(e.path(), task / e.path().filename(), fs::copy_options::recursive);
  }
  nlohmann::json profile = nlohmann::json::parse(std::ifstream(task / "task_profile.json"));
  edit(profile["workflow_config"]);
  std::ofstream(task / "task_profile.json") << profile.dump(2);
  return task;
}

struct TwinOutcome {
  int rc = -1;
  std::string log;  // what aura-host said, stdout then stderr
  nlohmann::json summary;
};

inline TwinOutcome twin_run(const std::filesystem::path& task, const std::filesystem::path& out_dir) {
  aura::host::HostRunOptions o;
  o.task_dir = task;
  o.plugin_paths = {std::filesystem::path(AURA_BINARY_DIR) / "lib/aura/plugins",
                    std::filesystem::path(AURA_BINARY_DIR) / "fixtures/plugins"};
  o.run.out_dir = out_dir;
  std::ostringstream said;
  aura::host::use_default_run(o, 0.0, said);
  o.run.source = "twin:fps=2";
  TwinOutcome r;
  std::ostringstream out, err;
  r.rc = aura::host::run_task(o, out, err);
  r.log = out.str() + err.str();
  if (std::ifstream summary(out_dir / "summary.json"); summary) r.summary = nlohmann::json::parse(summary);
  return r;
}

inline std::string read_file(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace aura::test
