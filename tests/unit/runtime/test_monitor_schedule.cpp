// A monitor's schedule: what its plugin declares in capabilities (plugin.h), overridden by
// the profile's workflow_config entry; malformed declarations are refused with the field.
#include <catch2/catch.hpp>

#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "aura/runtime/monitor_runner.hpp"

using aura::runtime::resolve_schedule;

namespace {

aura::task::PluginUse use_named(const std::string& name) {
  aura::task::PluginUse use;
  use.name = name;
  return use;
}

std::string refusal(const nlohmann::json& caps) {
  try {
    resolve_schedule(use_named("ears"), caps);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "accepted";
}

}  // namespace

TEST_CASE("without capabilities a monitor is fast, every frame, on the workspace stream") {
  const auto s = resolve_schedule(use_named("m"), std::nullopt);
  CHECK(s.every_n_frames == 1);
  CHECK_FALSE(s.slow);
  CHECK_FALSE(s.every_s);
  CHECK(s.streams == std::vector<std::string>{"workspace"});
  CHECK_FALSE(s.typed_input);
  CHECK_FALSE(s.recovers);
}

TEST_CASE("a monitor that declares \"recovers\" may come back from degraded (the mqtt monitor)") {
  CHECK(resolve_schedule(use_named("m"), nlohmann::json{{"recovers", true}}).recovers);
  CHECK_FALSE(resolve_schedule(use_named("m"), nlohmann::json{{"recovers", false}}).recovers);
}

TEST_CASE("declared capabilities set the schedule and the profile entry overrides them") {
  auto use = use_named("m");
  use.every_n_frames = 3;
  use.gate = "activity_active";
  const auto s = resolve_schedule(use, nlohmann::json{{"every_n_frames", 5}, {"slow", true},
                                                       {"streams", {"workspace", "wrist"}},
                                                       {"typed_input", true}, {"x-vendor", 1}});
  CHECK(s.every_n_frames == 3);
  CHECK(s.slow);
  CHECK(s.gate == "activity_active");
  CHECK(s.streams == std::vector<std::string>{"workspace", "wrist"});
  CHECK(s.typed_input);
  CHECK_FALSE(resolve_schedule(use, nlohmann::json{{"typed_input", false}}).typed_input);
}

TEST_CASE("malformed capabilities name the monitor and the field") {
  CHECK(refusal(nlohmann::json::array()) == "monitor 'ears': capabilities: expected a JSON object");
  CHECK(refusal({{"typed_input", "yes"}}) == "monitor 'ears': capabilities: typed_input must be a boolean");
  CHECK(refusal({{"every_n_frames", 0}}) ==
        "monitor 'ears': capabilities: every_n_frames must be an integer >= 1");
  CHECK(refusal({{"streams", nlohmann::json::array()}}) ==
        "monitor 'ears': capabilities: streams must be a non-empty array of strings");
  const std::string unknown = refusal({{"typed_inputs", true}});
  CHECK(unknown.find("unknown field \"typed_inputs\"") != std::string::npos);
  CHECK(unknown.find("typed_input, recovers)") != std::string::npos);
  CHECK(refusal({{"recovers", 1}}) == "monitor 'ears': capabilities: recovers must be a boolean");
}
