// Fuzzes load_task(): the first input byte picks one file of a copy of tasks/hand_layup
// (or the YAML profile of tasks/tea_preparation), the rest of the input becomes that
// file's content. Anything but a Task or a DiagnosticError (a crash, a sanitizer report,
// another exception) is a finding, and so is a message that misleads: one that is not
// valid UTF-8 (invalid bytes must be shown escaped), or yaml-cpp's "bad file" for what is
// a nesting limit.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

#include "aura/json/diagnostic.hpp"
#include "aura/task/loader.hpp"

namespace {

struct Target {
  const char* task;
  const char* file;
};
constexpr Target kTargets[] = {
    {"hand_layup", "task_dag.json"},      {"hand_layup", "state_schema.json"},
    {"hand_layup", "initial_scene.json"}, {"hand_layup", "robot_skills.json"},
    {"hand_layup", "named_positions.json"}, {"hand_layup", "task_profile.json"},
    {"tea_preparation", "task_profile.yaml"}, {"hand_layup", "programs/consolidate_with_roller_force.prog"},
};
constexpr std::size_t kTargetCount = sizeof kTargets / sizeof kTargets[0];

std::string read(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write(const std::filesystem::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << text;
}

// Scratch copies of the two tasks, made once per process.
const std::filesystem::path& scratch() {
  static const std::filesystem::path dir = [] {
    const std::filesystem::path root = std::filesystem::temp_directory_path() / ("aura_fuzz_task_" + std::to_string(::getpid()));
    std::filesystem::remove_all(root);
    std::filesystem::create_directories(root);
    for (const char* task : {"hand_layup", "tea_preparation"})
      std::filesystem::copy(std::filesystem::path(AURA_SOURCE_DIR) / "tasks" / task, root / task,
                            std::filesystem::copy_options::recursive);
    return root;
  }();
  return dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const Target& target = kTargets[data[0] % kTargetCount];
  const std::filesystem::path file = scratch() / target.task / target.file;
  const std::string original = read(file);
  write(file, std::string(reinterpret_cast<const char*>(data + 1), size - 1));
  try {
    const aura::task::Task task = aura::task::load_task(scratch() / target.task);
    (void)aura::task::dag_to_dot(task);
    (void)aura::task::to_read_task_json(task).dump();
  } catch (const aura::DiagnosticError& e) {
    if (e.diagnostics().empty()) __builtin_trap();  // a DiagnosticError always says why
    const std::string what = e.what();
    if (aura::printable_text(what) != what) __builtin_trap();  // raw invalid UTF-8 reached the user
    if (what.find("bad file") != std::string::npos) __builtin_trap();
  }
  write(file, original);
  return 0;
}
