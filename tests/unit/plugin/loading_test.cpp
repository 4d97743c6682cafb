#include <catch2/catch.hpp>

#include "aura/plugin/errors.hpp"
#include "aura/plugin/library.hpp"
#include "aura/plugin/registry.hpp"
#include "fixtures.hpp"

using aura::plugin::ErrorCode;
using aura::plugin::Kind;
using aura::plugin::load_plugin_library;
using aura::plugin::PluginError;
using aura::plugin::Registry;
using aura::plugin::SearchPath;

namespace {

std::string load_error(const std::string& name, ErrorCode expected) {
  try {
    load_plugin_library(fixtures::plugin(name), name);
  } catch (const PluginError& e) {
    CHECK(to_string(e.code()) == std::string(to_string(expected)));
    return e.what();
  }
  return "(loaded)";
}

}  // namespace

TEST_CASE("loading: a correct plugin is negotiated and described") {
  const auto plugin = load_plugin_library(fixtures::plugin("fixture_monitor"), "fixture_monitor");
  const auto& info = plugin->info();
  CHECK(info.name == "fixture_monitor");
  CHECK(info.version == "0.3.1");
  CHECK(info.description == "test fixture monitor");
  CHECK(info.kind == Kind::monitor);
  CHECK(info.abi_major == AURA_ABI_VERSION_MAJOR);
  CHECK(info.abi_minor == AURA_ABI_VERSION_MINOR);
  CHECK(info.path == fixtures::plugin("fixture_monitor"));
  CHECK(info.config_schema.at("type") == "object");
  CHECK(plugin->monitor().start != nullptr);
  CHECK(plugin->monitor().on_event == nullptr);  // set NULL by the plugin: optional
}

TEST_CASE("loading: no entry point") {
  const auto path = fixtures::plugin("fixture_no_entry").string();
  CHECK(load_error("fixture_no_entry", ErrorCode::not_a_plugin) ==
        path + " is not an AURA plugin: it does not export aura_plugin_entry (build it with aura_add_plugin() or "
               "AURA_PLUGIN(T))");
}

TEST_CASE("loading: not a shared object at all") {
  const auto path = fixtures::plugin("fixture_garbage").string();
  const std::string message = load_error("fixture_garbage", ErrorCode::not_a_plugin);
  CHECK(message.rfind(path + " is not an AURA plugin: it cannot be loaded (", 0) == 0);
}

TEST_CASE("loading: ABI major mismatch names both versions and the remedy") {
  const auto path = fixtures::plugin("fixture_major_mismatch").string();
  CHECK(load_error("fixture_major_mismatch", ErrorCode::abi_major_mismatch) ==
        "plugin \"fixture_major_mismatch\" (" + path +
            ") was built for AURA ABI 2.4 but this host speaks ABI 1.4; major versions must match: rebuild the "
            "plugin against the AURA SDK 1.x");
}

TEST_CASE("loading: a plugin built for a newer minor is refused") {
  const auto path = fixtures::plugin("fixture_newer_minor").string();
  CHECK(load_error("fixture_newer_minor", ErrorCode::newer_minor) ==
        "plugin \"fixture_newer_minor\" (" + path +
            ") needs AURA ABI 1.5 but this host provides only 1.4: upgrade aura-host to ABI 1.5 or later, or use a "
            "build of the plugin that needs at most 1.4");
}

TEST_CASE("loading: a required function is missing") {
  const auto path = fixtures::plugin("fixture_missing_function").string();
  CHECK(load_error("fixture_missing_function", ErrorCode::missing_function) ==
        "plugin \"fixture_missing_function\" (" + path +
            "): required monitor.on_frame is missing (NULL or beyond the struct_size the plugin was built with); "
            "the plugin is incomplete, rebuild it against the AURA SDK 1.4");
}

TEST_CASE("loading: the descriptor's name must match the file name") {
  const auto path = fixtures::plugin("fixture_misnamed").string();
  CHECK(load_error("fixture_misnamed", ErrorCode::invalid_descriptor) ==
        path + " declares the plugin name \"fixture_monitor\" but its file name says \"fixture_misnamed\"; rename "
               "the file to aura_fixture_monitor.so or fix the descriptor");
}

TEST_CASE("loading: an older, smaller table loads with its missing fields absent") {
  const auto plugin = load_plugin_library(fixtures::plugin("fixture_old_struct"), "fixture_old_struct");
  const auto& m = plugin->monitor();
  CHECK(m.struct_size == sizeof(std::uint32_t) + 3 * sizeof(void*) + /*padding*/ 4);
  CHECK(m.struct_size < sizeof(aura_monitor_api));
  CHECK(m.on_frame != nullptr);
  CHECK(m.on_event == nullptr);      // beyond struct_size: the poison pointer behind it is never read
  CHECK(m.capabilities == nullptr);
}

TEST_CASE("registry: loads once by name and refuses a second plugin with the same name") {
  Registry registry(SearchPath({{fixtures::plugin_dir(), "--plugin-path"}}));
  const auto a = registry.load("fixture_monitor");
  const auto b = registry.load("fixture_monitor");
  CHECK(a == b);
  CHECK(registry.load_file(fixtures::plugin("fixture_monitor")) == a);
  try {
    registry.load_file(fixtures::duplicate_dir() / "aura_fixture_monitor.so");
    FAIL("a second plugin named fixture_monitor was accepted");
  } catch (const PluginError& e) {
    CHECK(e.code() == ErrorCode::duplicate_name);
    CHECK(std::string(e.what()) ==
          "two plugins named \"fixture_monitor\":\n  " + fixtures::plugin("fixture_monitor").string() + "\n  " +
              (fixtures::duplicate_dir() / "aura_fixture_monitor.so").string() +
              "\nremove or rename all but one, or leave their directories out of the search path");
  }
  registry.load("fixture_engine");
  const auto plugins = registry.plugins();
  REQUIRE(plugins.size() == 2);
  CHECK(plugins[0].name == "fixture_engine");
  CHECK(plugins[1].name == "fixture_monitor");
}
