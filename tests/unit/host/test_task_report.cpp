// What aura-host prints about a task (aura/host/task_report.hpp): the --check summary and
// the DAG as a PNG.
#include <catch2/catch.hpp>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "aura/host/task_report.hpp"
#include "aura/task/loader.hpp"

using aura::host::write_dag_png;
using aura::host::write_summary;
using aura::task::Task;

namespace {
const std::filesystem::path kTasks = std::filesystem::path(AURA_SOURCE_DIR) / "tasks";

Task load_or_report(const std::filesystem::path& dir) {
  try {
    return aura::task::load_task(dir);
  } catch (const aura::DiagnosticError& e) {
    FAIL("task " << dir << " has diagnostics:\n" << e.what());
  }
  throw std::logic_error("unreachable");
}
}  // namespace

TEST_CASE("the summary describes the loaded task", "[host][task]") {
  const Task task = load_or_report(kTasks / "hand_layup");
  std::ostringstream summary;
  write_summary(summary, task);
  const std::string text = summary.str();
  CHECK(text.find("18 nodes in 5 phases") != std::string::npos);
  CHECK(text.find("skills: 14 (4 dispatched automatically)") != std::string::npos);
  CHECK(text.find("state variables: 15") != std::string::npos);
  CHECK(text.find("replay (plugin replay)  [disabled]") != std::string::npos);
}

TEST_CASE("write_dag_png renders the DAG with Graphviz when dot is installed", "[host][task]") {
  const Task task = load_or_report(kTasks / "hand_layup");
  const std::filesystem::path png = std::filesystem::temp_directory_path() / ("aura_dag_" + std::to_string(::getpid()) + ".png");
  bool has_dot = false;
  if (const char* path = std::getenv("PATH")) {
    std::stringstream dirs(path);
    for (std::string dir; std::getline(dirs, dir, ':');) has_dot = has_dot || std::filesystem::exists(std::filesystem::path(dir) / "dot");
  }
  if (!has_dot) {
    CHECK_THROWS_AS(write_dag_png(task, png), std::runtime_error);
    return;
  }
  write_dag_png(task, png);
  std::ifstream in(png, std::ios::binary);
  char magic[8] = {};
  in.read(magic, 8);
  CHECK(std::string(magic + 1, 3) == "PNG");
  CHECK(std::filesystem::file_size(png) > 1000);
  std::filesystem::remove(png);
  CHECK_THROWS_AS(write_dag_png(task, "/nonexistent_dir/x.png"), std::runtime_error);
}

