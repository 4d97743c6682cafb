// Configuration: the published schema, the checks beyond it, and the scene cross-check.
#include <catch2/catch.hpp>

#include "auraplug/perception/config.hpp"
#include "synthetic_scene.hpp"

using namespace aura::perception;
using namespace aura::perception::test;

namespace {

std::vector<std::string> problems_of(const nlohmann::json& config) {
  try {
    parse_config(config, "profile.json#/workflow_config/monitors/perception");
  } catch (const aura::DiagnosticError& e) {
    std::vector<std::string> out;
    for (const auto& d : e.diagnostics()) out.push_back(d.to_string());
    return out;
  }
  return {};
}

bool any_contains(const std::vector<std::string>& lines, const std::string& a, const std::string& b) {
  for (const auto& l : lines)
    if (l.find(a) != std::string::npos && l.find(b) != std::string::npos) return true;
  return false;
}

}  // namespace

TEST_CASE("a complete colour configuration parses into its values") {
  nlohmann::json j = two_table_config();
  j["occlusion_timeout_s"] = 2.5;
  j["overlay"] = {{"dir", "/tmp/overlays"}, {"every_n_frames", 5}};
  j["region_fill"] = "holes";
  const PerceptionConfig c = parse_config(j);
  CHECK(c.backend == Backend::color);
  CHECK(c.color.labels.at("bottle").min_area_px == 150);
  CHECK(c.color.labels.at("table").ranges[0].hi[1] == 255);
  CHECK(c.regions.at("table") == std::vector<std::string>{"storage_area", "workplace"});
  CHECK(c.objects.at("bottle").size() == 2);
  CHECK(c.storage_region == "storage_area");
  CHECK(c.min_overlap == 0.6);
  CHECK(c.occlusion_timeout_s == 2.5);
  CHECK(c.region_fill == RegionFill::holes);
  CHECK(c.overlay->every_n_frames == 5);
  CHECK(c.region_label_of("workplace") == "table");
  CHECK(c.object_label_of("mixing_cup") == "cup");
}

TEST_CASE("configuration errors name the pointer and what was expected") {
  nlohmann::json j = two_table_config();
  j["min_overlap"] = 1.5;
  j["colour"] = true;
  auto p = problems_of(j);
  CHECK(any_contains(p, "/min_overlap", "1.5"));
  CHECK(any_contains(p, "colour", ""));
  CHECK_THAT(p.at(0), Catch::StartsWith("profile.json#/workflow_config/monitors/perception"));

  j = two_table_config();
  j["backend"] = "http";
  CHECK(any_contains(problems_of(j), "/http", "missing"));

  j = two_table_config();
  j["storage_region"] = "shelf";
  CHECK(any_contains(problems_of(j), "/storage_region", "\"shelf\""));

  j = two_table_config();
  j["objects"]["bottle"] = {"resin_bottle", "storage_area"};
  CHECK(any_contains(problems_of(j), "/objects/bottle/1", "again"));

  j = two_table_config();
  j["objects"]["lid"] = {"lid"};
  CHECK(any_contains(problems_of(j), "/objects/lid", "label the color backend produces"));

  j = two_table_config();
  j["color"]["labels"]["table"]["ranges"][0]["lo"][0] = 30;
  CHECK(any_contains(problems_of(j), "/color/labels/table/ranges/0/lo/0", "lo <= hi"));

  j = two_table_config();
  j["color"]["labels"]["table"]["ranges"][0]["lo"] = {1, 2};
  CHECK(any_contains(problems_of(j), "/color/labels/table/ranges/0/lo", ""));

  j = two_table_config();
  j["regions"] = nlohmann::json::object();
  CHECK(any_contains(problems_of(j), "/regions", "empty"));

  j = two_table_config();
  j["schedule"] = {{"every_n_frames", 2}, {"every_s", 1.0}};
  CHECK(any_contains(problems_of(j), "/schedule", "both"));

  nlohmann::json aruco = {{"backend", "aruco"},
                          {"aruco", {{"markers", {{"7", {{"label", "m"}}}}}, {"marker_length_m", 0.05}}},
                          {"regions", {{"m", {"workplace"}}}},
                          {"objects", {{"m", {"x"}}}}};
  p = problems_of(aruco);
  CHECK(any_contains(p, "/aruco/camera", "both"));
  CHECK(any_contains(p, "/objects/m", "one role per label"));
  aruco["aruco"]["markers"] = {{"seven", {{"label", "m"}}}};
  CHECK(any_contains(problems_of(aruco), "/aruco/markers", "seven"));
}

TEST_CASE("every configured id must exist in the initial scene") {
  const PerceptionConfig c = parse_config(two_table_config());
  CHECK(check_against_scene(c, hand_layup_scene()).empty());
  nlohmann::json scene = hand_layup_scene();
  scene["objects"].erase(2);  // no mixing_cup
  scene["regions"].erase(1);  // no workplace
  const auto problems = check_against_scene(c, scene);
  REQUIRE(problems.size() == 2);
  CHECK(problems[0].pointer == "/regions/table/1");
  CHECK_THAT(problems[0].message, Catch::Contains("\"workplace\"") && Catch::Contains("region id"));
  CHECK(problems[1].pointer == "/objects/cup/0");
}
