// Where the test fixture plugins and tasks are (tests/fixtures/plugins/CMakeLists.txt).
#pragma once

#include <filesystem>
#include <string>

namespace fixtures {

inline std::filesystem::path plugin_dir() { return std::filesystem::path(AURA_BINARY_DIR) / "fixtures" / "plugins"; }
inline std::filesystem::path duplicate_dir() {
  return std::filesystem::path(AURA_BINARY_DIR) / "fixtures" / "plugins_duplicate";
}
inline std::filesystem::path plugin(const std::string& name) { return plugin_dir() / ("aura_" + name + ".so"); }
inline std::filesystem::path task(const std::string& name) {
  return std::filesystem::path(AURA_SOURCE_DIR) / "tests" / "fixtures" / "tasks" / name;
}

}  // namespace fixtures
