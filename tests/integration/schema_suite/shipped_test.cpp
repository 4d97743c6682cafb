// Every schema the project ships compiles under the validator's subset (a keyword outside
// it is refused at compile, so a shipped schema that used one would fail here rather than
// at a user's first run): the task file schemas, the workflow config, the twin script, the
// hybrid_bt model answer, and the config_schema of every plugin in the build's plugin
// directory (load_plugin_library compiles it).
#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include "auraplug/hybrid_bt/model_prompt.hpp"
#include "aura/json/schema.hpp"
#include "aura/plugin/library.hpp"
#include "aura/task/workflow_config.hpp"
#include "aura/twin/script.hpp"

namespace fs = std::filesystem;
using aura::json::Schema;

namespace {

std::string compile_error(const nlohmann::json& schema) {
  try {
    (void)Schema::compile(schema);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("shipped schemas: the task file schemas compile") {
  const fs::path dir = fs::path(AURA_SOURCE_DIR) / "core" / "src" / "task" / "schemas";
  std::size_t n = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() != ".json") continue;
    std::ifstream in(entry.path());
    std::stringstream text;
    text << in.rdbuf();
    INFO(entry.path().string());
    CHECK(compile_error(nlohmann::json::parse(text.str())) == "");
    ++n;
  }
  CHECK(n == 6);  // task_dag, task_profile, state_schema, robot_skills, initial_scene, named_positions
}

TEST_CASE("shipped schemas: workflow config, twin script and model answer compile") {
  CHECK(compile_error(aura::task::workflow_config_schema()) == "");
  CHECK(compile_error(aura::twin::twin_script_schema()) == "");
  CHECK(compile_error(aura::hybrid_bt::answer_schema()) == "");
}

TEST_CASE("shipped schemas: every built plugin loads, its config_schema compiled") {
  const fs::path dir = fs::path(AURA_BINARY_DIR) / "lib" / "aura" / "plugins";
  std::set<std::string> loaded;
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string file = entry.path().filename().string();
    if (file.rfind("aura_", 0) != 0 || entry.path().extension() != ".so") continue;
    const std::string name = file.substr(5, file.size() - 8);
    INFO(entry.path().string());
    CHECK_NOTHROW(aura::plugin::load_plugin_library(entry.path(), name));
    loaded.insert(name);
  }
  for (const char* name : {"activity", "affordance", "gesture", "intent", "observed_progress", "perception",
                           "performance", "replay", "sim_poses", "sound", "hybrid_bt", "prog"}) {
    INFO(name);
    CHECK(loaded.count(name) == 1);
  }
}
