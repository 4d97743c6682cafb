// aura-host --check on the plugin side (aura/host/host_run.hpp check_task): the instance
// table, and every plugin error of a task in one run; and --list-plugins.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "aura/host/host_commands.hpp"
#include "aura/host/host_run.hpp"
#include "fixtures.hpp"

using aura::host::HostOptions;
namespace fs = std::filesystem;

namespace {

struct Output {
  int rc;
  std::string out;
  std::string err;
};

Output check(const fs::path& task) {
  ::unsetenv("AURA_PLUGIN_PATH");
  aura::host::HostRunOptions options;
  options.task_dir = task;
  options.plugin_paths = {fixtures::plugin_dir()};
  std::ostringstream out, err;
  const int rc = aura::host::check_task(options, out, err);
  return {rc, out.str(), err.str()};
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

// The lines from the "plugins: N use(s)" line on (the task summary comes before it).
std::vector<std::string> plugin_lines(const std::string& text) {
  const auto all = lines(text);
  const auto it = std::find_if(all.begin(), all.end(), [](const std::string& l) { return l.rfind("plugins: ", 0) == 0; });
  return {it, all.end()};
}

// A copy of a fixture task whose profile text is edited, removed at the end of the test.
struct EditedTask {
  fs::path dir;
  EditedTask(const std::string& fixture, const std::string& from, const std::string& to)
      : dir(fs::temp_directory_path() / ("aura_check_" + fixture + "_edited")) {
    fs::remove_all(dir);
    fs::copy(fixtures::task(fixture), dir, fs::copy_options::recursive);
    std::ifstream in(dir / "task_profile.json");
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const auto at = text.find(from);
    REQUIRE(at != std::string::npos);
    text.replace(at, from.size(), to);
    std::ofstream(dir / "task_profile.json", std::ios::trunc) << text;
  }
  ~EditedTask() { fs::remove_all(dir); }
};

}  // namespace

TEST_CASE("check: a correct task loads and creates every enabled plugin") {
  const auto result = check(fixtures::task("plugin_check_ok"));
  INFO(result.err);
  CHECK(result.rc == 0);
  CHECK(result.err.empty());
  const auto out = plugin_lines(result.out);
  REQUIRE(out.size() == 8);
  CHECK(out[0] == "plugins: 5 use(s)");
  const std::string p = fixtures::plugin_dir().string();
  CHECK(out[1].rfind("INSTANCE            KIND             PLUGIN              VERSION  STATUS    PATH", 0) == 0);
  CHECK(out[2] == "camera_watch        monitor          fixture_monitor     0.3.1    ok        " + p +
                      "/aura_fixture_monitor.so");
  CHECK(out[3] == "fixture_old_struct  monitor          fixture_old_struct  1.0.0    ok        " + p +
                      "/aura_fixture_old_struct.so");
  CHECK(out[4] == "fixture_throws      monitor          fixture_throws      -        disabled  -");
  CHECK(out[5] == "arm                 skill_executor   fixture_executor    0.9.0    ok        " + p +
                      "/aura_fixture_executor.so");
  CHECK(out[6] == "fixture_engine      decision_engine  fixture_engine      1.1.0    ok        " + p +
                      "/aura_fixture_engine.so");
  CHECK(out[7] == "check passed");
}

TEST_CASE("check: every error of a task is printed, and the check fails") {
  const auto task = fixtures::task("plugin_check_errors");
  const auto result = check(task);
  CHECK(result.rc == 1);
  const std::string profile = (task / "task_profile.json").string();
  const std::string p = fixtures::plugin_dir().string();
  const auto err = lines(result.err);
  std::vector<std::string> expected = {
      "error: " + profile + ": /workflow_config/monitors/0: plugin \"no_such_plugin\" not found: no "
                            "aura_no_such_plugin.so in any of these directories:",
      "  " + (task / "plugins").string() + " (task plugins/, does not exist)",
      "  " + p + " (--plugin-path)",
  };
  REQUIRE(err.size() > 4);
  CHECK(std::vector<std::string>(err.begin(), err.begin() + 3) == expected);
  // After the (build-dependent) installed directory line comes the remedy, then the rest.
  auto it = std::find(err.begin(), err.end(),
                      "build or install the plugin there, or add its directory with --plugin-path or AURA_PLUGIN_PATH");
  REQUIRE(it != err.end());
  CHECK(std::vector<std::string>(it + 1, err.end()) ==
        std::vector<std::string>{
            "error: " + profile + ": /workflow_config/monitors/1/config/colour: invalid config for plugin "
                                  "\"fixture_monitor\": unknown field \"colour\" (allowed: emit_on_frame, label)",
            "error: " + profile + ": /workflow_config/monitors/1/config/label: invalid config for plugin "
                                  "\"fixture_monitor\": found integer 3, expected string",
            "error: " + profile + ": /workflow_config/monitors/2: instance \"fixture_create_fails\" (plugin "
                                  "\"fixture_create_fails\"): create failed with AURA_INVALID_ARGUMENT: camera "
                                  "/dev/video9 is not connected",
            "error: " + profile + ": /workflow_config/monitors/3: plugin \"fixture_major_mismatch\" (" + p +
                "/aura_fixture_major_mismatch.so) was built for AURA ABI 2.4 but this host speaks ABI 1.4; major "
                "versions must match: rebuild the plugin against the AURA SDK 1.x",
            "error: " + profile + ": /workflow_config/decision_engine: instance \"fixture_executor\" (plugin "
                                  "\"fixture_executor\"): the plugin is a skill_executor, but it is used as a "
                                  "decision_engine",
            "check failed: 6 error(s)"});
  // Every use still has its row.
  CHECK(result.out.find("no_such_plugin") != std::string::npos);
  CHECK(result.out.find("check passed") == std::string::npos);
}

TEST_CASE("check: an engine mode reaches only an engine whose config declares one") {
  // fixture_engine's config schema has no "mode" (additionalProperties false): naming a mode
  // for it is an error at the decision_engine entry, not an unknown config field.
  const EditedTask edited("plugin_check_ok", R"("plugin": "fixture_engine",)", R"("plugin": "fixture_engine", "mode": "bt-only",)");
  const auto result = check(edited.dir);
  CHECK(result.rc == 1);
  CHECK(lines(result.err) ==
        std::vector<std::string>{"error: " + (edited.dir / "task_profile.json").string() +
                                     ": /workflow_config/decision_engine: \"mode\": \"bt-only\" is set, but decision "
                                     "engine \"fixture_engine\" declares no \"mode\" in its config schema, so it "
                                     "cannot honour it; remove \"mode\"",
                                 "check failed: 1 error(s)"});
}

TEST_CASE("check: profile problems are reported with file and line:column, and nothing is loaded") {
  {
    const EditedTask edited("plugin_check_ok", R"("monitors": [)", R"("monitors": [})");
    const auto result = check(edited.dir);
    CHECK(result.rc == 1);
    INFO(result.err);
    CHECK(lines(result.err).front().rfind("error: " + (edited.dir / "task_profile.json").string() + ":5:18: invalid JSON: ", 0) == 0);
    CHECK(result.out.find("plugins:") == std::string::npos);
  }
  {
    const EditedTask edited("plugin_check_ok", R"("workflow_config")", R"("workflow")");
    const auto result = check(edited.dir);
    CHECK(result.rc == 1);
    CHECK_THAT(result.err, Catch::Contains(edited.dir.string() + "/task_profile.json: missing required field \"workflow_config\""));
  }
}

TEST_CASE("check: a folder that is no task directory is refused") {
  const fs::path dir = fs::temp_directory_path() / "aura_check_no_task_here";
  fs::remove_all(dir);
  const auto result = check(dir);
  CHECK(result.rc == 1);
  CHECK_THAT(result.err, Catch::Contains("found no task directory here"));
  std::ostringstream out, err;
  CHECK(aura::host::check_task(aura::host::HostRunOptions{}, out, err) == 1);
  CHECK_THAT(err.str(), Catch::Contains("found no task directory here"));
}

TEST_CASE("list plugins: every plugin file on the search path, and every one that cannot load") {
  ::unsetenv("AURA_PLUGIN_PATH");
  HostOptions options;
  options.plugin_paths = {fixtures::plugin_dir()};
  std::ostringstream out, err;
  CHECK(aura::host::list_plugins(options, out, err) == 1);  // the fixtures include broken plugins
  const std::string text = out.str();
  CHECK(text.find("  fixture_engine  decision_engine  1.1.0  ABI 1.0  " + fixtures::plugin("fixture_engine").string()) !=
        std::string::npos);
  CHECK(text.find("      decides by one world flag") != std::string::npos);
  CHECK(err.str().find("error: " + fixtures::plugin("fixture_no_entry").string() + " is not an AURA plugin") !=
        std::string::npos);
  CHECK(err.str().find("fixture_newer_minor") != std::string::npos);
}
