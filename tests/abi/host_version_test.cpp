// The ABI across versions, through the real loader and instances with the host's ABI
// version injected (aura::plugin::HostAbi): plugins built against this SDK that use only
// 1.0 features load and work on a 1.0 and a 1.1 host; a plugin that needs a newer minor
// is refused naming both minors; 1.4's additions (create_with_error, get_*, describe)
// are used by a 1.4 host and stay invisible to an older one.
#include <catch2/catch.hpp>

#include <filesystem>
#include <string>

#include <aura/plugin.h>

#include "aura/plugin/errors.hpp"
#include "aura/plugin/host_services.hpp"
#include "aura/plugin/instance.hpp"
#include "aura/plugin/library.hpp"

using aura::plugin::DecisionEngineInstance;
using aura::plugin::DefaultHostServices;
using aura::plugin::ErrorCode;
using aura::plugin::HostAbi;
using aura::plugin::load_plugin_library;
using aura::plugin::MonitorInstance;
using aura::plugin::PluginError;
using nlohmann::json;

namespace {

std::filesystem::path fixture(const std::string& name) {
  return std::filesystem::path(AURA_BINARY_DIR) / "fixtures" / "plugins" / ("aura_" + name + ".so");
}

aura::plugin::FrameView frame(std::uint64_t sequence) {
  static const std::uint8_t pixel[3] = {};
  aura::plugin::FrameView f;
  f.width = 1;
  f.height = 1;
  f.stride = 3;
  f.sequence = sequence;
  f.stream = "workspace";
  f.data = pixel;
  return f;
}

std::string create_error(const HostAbi& host) {
  DefaultHostServices services;
  try {
    MonitorInstance m(load_plugin_library(fixture("fixture_throws"), "fixture_throws", host), "t",
                      json{{"throw_in", "create"}}, services);
  } catch (const PluginError& e) {
    return e.what();
  }
  return "(created)";
}

}  // namespace

TEST_CASE("abi hosts: a C++ engine built with this SDK that uses only 1.0 loads and decides on 1.0 and 1.1 hosts") {
  for (const std::uint32_t minor : {0u, 1u}) {
    INFO("host ABI 1." << minor);
    const auto plugin = load_plugin_library(fixture("fixture_engine"), "fixture_engine", HostAbi{1, minor});
    CHECK(plugin->info().abi_minor == 0);  // what it requires, apart from what it was built with
    CHECK(plugin->info().sdk_abi_minor == 0);  // the 1.4 field is beyond what this host reads
    CHECK(plugin->descriptor().create_with_error == nullptr);
    CHECK(plugin->decision_engine().describe == nullptr);
    DefaultHostServices services;
    DecisionEngineInstance engine(plugin, "engine", json{{"action", "bring_resin"}}, services);
    CHECK(json::parse(engine.decide(R"({"ready":true})"))["action"] == "bring_resin");
    CHECK_FALSE(engine.supports_describe());
  }
  const auto current = load_plugin_library(fixture("fixture_engine"), "fixture_engine");
  CHECK(current->info().abi_minor == 0);
  CHECK(current->info().sdk_abi_minor == AURA_ABI_VERSION_MINOR);
}

TEST_CASE("abi hosts: a C monitor that requires 1.0 gets a 1.0 host table and emits on a 1.0 and a 1.1 host") {
  for (const std::uint32_t minor : {0u, 1u}) {
    INFO("host ABI 1." << minor);
    const auto plugin = load_plugin_library(fixture("fixture_v10_monitor"), "fixture_v10_monitor", HostAbi{1, minor});
    CHECK(plugin->info().abi_minor == 0);
    DefaultHostServices services;
    MonitorInstance monitor(plugin, "cam", json{{"emit_on_frame", true}}, services);
    monitor.start();
    monitor.on_frame(frame(7));
    monitor.stop();
    REQUIRE(services.evidence().size() == 1);
    CHECK(services.evidence()[0].patch == json::parse(R"({"state": {"fixture_frames": 7}})"));
  }
}

TEST_CASE("abi hosts: a failed create reports its reason on every host: last_error(NULL) before 1.4, the callback on 1.4") {
  const std::string expected =
      "instance \"t\" (plugin \"fixture_throws\"): create failed with AURA_ERROR: model file weights.bin is corrupt";
  CHECK(create_error(HostAbi{1, 0}) == expected);
  CHECK(create_error(HostAbi{1, 3}) == expected);
  CHECK(create_error(HostAbi{}) == expected);
  CHECK(load_plugin_library(fixture("fixture_throws"), "fixture_throws")->descriptor().create_with_error != nullptr);
}

TEST_CASE("abi hosts: a plugin that needs a newer minor is refused, naming both minors") {
  const auto path = fixture("fixture_executor").string();  // overrides maintain: requires 1.3
  try {
    load_plugin_library(path, "fixture_executor", HostAbi{1, 1});
    FAIL("a 1.1 host loaded a plugin that requires 1.3");
  } catch (const PluginError& e) {
    CHECK(e.code() == ErrorCode::newer_minor);
    CHECK(std::string(e.what()) ==
          "plugin \"fixture_executor\" (" + path + ") needs AURA ABI 1.3 (built with SDK 1." +
              std::to_string(AURA_ABI_VERSION_MINOR) +
              ") but this host provides only 1.1: upgrade aura-host to ABI 1.3 or later, or use a build of the "
              "plugin that needs at most 1.1");
  }
  CHECK(load_plugin_library(path, "fixture_executor", HostAbi{1, 3})->skill_executor().maintain != nullptr);
}

TEST_CASE("abi hosts: a host cannot present a minor newer than its own") {
  CHECK_THROWS_AS(load_plugin_library(fixture("fixture_engine"), "fixture_engine", HostAbi{1, AURA_ABI_VERSION_MINOR + 1}),
                  std::invalid_argument);
}
