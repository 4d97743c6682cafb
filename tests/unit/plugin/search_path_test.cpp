#include <catch2/catch.hpp>

#include "aura/plugin/errors.hpp"
#include "aura/plugin/search_path.hpp"
#include "fixtures.hpp"

using aura::plugin::ErrorCode;
using aura::plugin::PluginError;
using aura::plugin::SearchPath;
namespace fs = std::filesystem;

namespace {

std::string error_of(const SearchPath& path, const std::string& name, ErrorCode expected) {
  try {
    path.find(name);
  } catch (const PluginError& e) {
    CHECK(e.code() == expected);
    return e.what();
  }
  return "(found)";
}

}  // namespace

TEST_CASE("search path: task plugins, --plugin-path, AURA_PLUGIN_PATH, then the installed directory") {
  const auto path = SearchPath::standard(fs::path("/tasks/t"), {"/opt/a", "/opt/b"}, "/env/one::/env/two:",
                                         "/usr/local/bin/aura-host");
  std::vector<std::string> dirs;
  for (const auto& d : path.dirs()) dirs.push_back(d.path.string() + " (" + d.origin + ")");
  CHECK(dirs == std::vector<std::string>{"/tasks/t/plugins (task plugins/)", "/opt/a (--plugin-path)",
                                         "/opt/b (--plugin-path)", "/env/one (AURA_PLUGIN_PATH)",
                                         "/env/two (AURA_PLUGIN_PATH)",
                                         "/usr/local/lib/aura/plugins (installed plugins)"});
}

TEST_CASE("search path: relative directories become absolute") {
  const auto path = SearchPath::standard(std::nullopt, {"rel/dir"}, "", "");
  REQUIRE(path.dirs().size() == 1);
  CHECK(path.dirs()[0].path == (fs::current_path() / "rel/dir").lexically_normal());
}

TEST_CASE("search path: a plugin is found as aura_<name>.so") {
  const SearchPath path({{"/nonexistent", "--plugin-path"}, {fixtures::plugin_dir(), "--plugin-path"}});
  CHECK(path.find("fixture_monitor") == fixtures::plugin("fixture_monitor"));
}

TEST_CASE("search path: not found lists every place searched") {
  const SearchPath path({{"/nonexistent/plugins", "task plugins/"}, {fixtures::plugin_dir(), "--plugin-path"}});
  CHECK(error_of(path, "nope", ErrorCode::not_found) ==
        "plugin \"nope\" not found: no aura_nope.so in any of these directories:\n"
        "  /nonexistent/plugins (task plugins/, does not exist)\n"
        "  " + fixtures::plugin_dir().string() + " (--plugin-path)\n"
        "build or install the plugin there, or add its directory with --plugin-path or AURA_PLUGIN_PATH");
}

TEST_CASE("search path: one name in two directories is an error naming both files") {
  const SearchPath path({{fixtures::plugin_dir(), "--plugin-path"}, {fixtures::duplicate_dir(), "AURA_PLUGIN_PATH"}});
  CHECK(error_of(path, "fixture_monitor", ErrorCode::duplicate_name) ==
        "two plugins named \"fixture_monitor\":\n"
        "  " + fixtures::plugin("fixture_monitor").string() + "\n"
        "  " + (fixtures::duplicate_dir() / "aura_fixture_monitor.so").string() + "\n"
        "remove or rename all but one, or leave their directories out of the search path");
  // The same directory twice is one file, not two plugins.
  const SearchPath twice({{fixtures::plugin_dir(), "--plugin-path"}, {fixtures::plugin_dir(), "AURA_PLUGIN_PATH"}});
  CHECK(twice.find("fixture_monitor") == fixtures::plugin("fixture_monitor"));
}

TEST_CASE("search path: all plugin files, in search order then by name, without repeats") {
  const SearchPath path({{fixtures::duplicate_dir(), "a"}, {fixtures::plugin_dir(), "b"}, {fixtures::plugin_dir(), "c"}});
  const auto files = path.all_plugin_files();
  REQUIRE(files.size() >= 3);
  CHECK(files[0] == fixtures::duplicate_dir() / "aura_fixture_monitor.so");
  CHECK(std::is_sorted(files.begin() + 1, files.end()));
  CHECK(std::count(files.begin(), files.end(), fixtures::plugin("fixture_engine")) == 1);
}

TEST_CASE("search path: the running program is known") {
  CHECK(aura::plugin::current_executable().filename() == "test_plugin");
}
