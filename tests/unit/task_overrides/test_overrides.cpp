// --set overrides: applied to the profile before validation, so they get the file's checks.
#include <catch2/catch.hpp>

#include "aura/task/loader.hpp"
#include "aura/task/overrides.hpp"

using nlohmann::json;

namespace {
json apply(json doc, const std::vector<std::string>& texts, std::vector<aura::Diagnostic>& out) {
  aura::task::apply_overrides(doc, aura::task::parse_overrides(texts, out), out);
  return doc;
}
const json kProfile = {
    {"workflow_config",
     {{"monitors", json::array({{{"name", "perception"}, {"plugin", "perception"}, {"enabled", true}},
                                {{"name", "intent"}, {"plugin", "intent"}, {"priority", 5}}})},
      {"loop", {{"rate_hz", 30}}}}},
    {"sop", "x"}};
}  // namespace

TEST_CASE("overrides reach objects, array items by name or index, and parse values as JSON") {
  std::vector<aura::Diagnostic> out;
  const json doc = apply(kProfile,
                         {"workflow_config.monitors.perception.enabled=false", "workflow_config.monitors.1.priority=80",
                          "workflow_config.loop.rate_hz=12.5", "sop=Wear gloves first."},
                         out);
  CHECK(out.empty());
  CHECK(doc["workflow_config"]["monitors"][0]["enabled"] == false);
  CHECK(doc["workflow_config"]["monitors"][1]["priority"] == 80);
  CHECK(doc["workflow_config"]["loop"]["rate_hz"] == 12.5);
  CHECK(doc["sop"] == "Wear gloves first.");
}

TEST_CASE("a bad override names itself and the segment that was not found") {
  std::vector<aura::Diagnostic> out;
  apply(kProfile, {"workflow_config.monitors.gaze.enabled=false", "no_equals_sign", "sop.inner=1"}, out);
  REQUIRE(out.size() == 3);
  CHECK(out[0].file == "--set");
  CHECK(out[0].message.find("expected key.path=value") != std::string::npos);  // parsing comes first
  CHECK(out[1].message.find("found no \"gaze\" in workflow_config.monitors") != std::string::npos);
  CHECK(out[2].message.find("not an object or array") != std::string::npos);
}

TEST_CASE("load_task applies overrides before validating, so a misspelt field is an error") {
  aura::task::LoadOptions options;
  options.overrides = {"workflow_config.monitors.perception.enabled=false"};
  const auto task = aura::task::load_task(AURA_SOURCE_DIR "/tasks/hand_layup", options);
  bool found = false;
  for (const auto& use : task.profile.workflow.monitors) {
    if (use.name == "perception") {
      found = true;
      CHECK_FALSE(use.enabled);
    }
  }
  CHECK(found);
  options.overrides = {"workflow_config.loop.rate_hz_typo=3"};
  CHECK_THROWS_WITH(aura::task::load_task(AURA_SOURCE_DIR "/tasks/hand_layup", options),
                    Catch::Contains("rate_hz_typo"));
}
