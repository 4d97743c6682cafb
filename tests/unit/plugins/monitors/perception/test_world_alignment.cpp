// The monitor's patches are accepted, without a single rejection, by the world model's own
// evidence parser (aura/world/evidence.hpp) for the scene they were configured against.
#include <catch2/catch.hpp>

#include "auraplug/perception/evidence.hpp"
#include "auraplug/perception/segmenter.hpp"
#include "aura/world/evidence.hpp"
#include "aura/world/field_table.hpp"
#include "synthetic_scene.hpp"

using namespace aura::perception;
using namespace aura::perception::test;

TEST_CASE("every patch of a transfer-and-occlusion run parses cleanly in the world model") {
  aura::world::WorldSpec spec;
  spec.task = "hand_layup";
  const nlohmann::json scene = hand_layup_scene();
  for (const auto& r : scene["regions"]) spec.regions.push_back({r["id"].get<std::string>(), r["kind"].get<std::string>(), ""});
  for (const auto& o : scene["objects"]) {
    aura::world::ObjectSpec object;
    object.id = o["id"].get<std::string>();
    object.object_class = o["class"].get<std::string>();
    object.location = o["location"].get<std::string>();
    spec.objects.push_back(object);
  }
  const aura::world::FieldTable fields(spec);

  nlohmann::json config_json = two_table_config();
  config_json["occlusion_timeout_s"] = 0.3;
  const PerceptionConfig config = parse_config(config_json);
  ColorSegmenter segmenter(config.color);
  SceneTracker tracker(config);
  EvidenceBuilder evidence(config.full_refresh_frames);
  int patches = 0, location_writes = 0;
  for (int k = 0; k < 24; ++k) {
    std::optional<cv::Rect> arm;
    if (k >= 12 && k < 20) arm = cv::Rect(520, 0, 50, 400);  // hides the hardener long enough to time out
    const int resin_x = std::max(150, 450 - 30 * k);
    const cv::Mat frame = draw(make_scene({{resin_x, 300}, {540, 300}}, {{120, 400}}, arm));
    const auto& state = tracker.update(segmenter.segment(frame), static_cast<std::int64_t>(k) * 100'000'000,
                                       static_cast<std::uint64_t>(k));
    const auto patch = evidence.build(state);
    if (!patch) continue;
    ++patches;
    const auto parsed = aura::world::parse_patch(fields, *patch);
    INFO("frame " << k << ": " << patch->dump());
    for (const auto& r : parsed.rejections) FAIL_CHECK(r.to_string());
    CHECK(parsed.ok());
    location_writes += static_cast<int>(parsed.writes.size());
    REQUIRE(parsed.extensions.size() == 1);
    CHECK(parsed.extensions[0].first == "x-perception");
  }
  CHECK(patches >= 4);
  CHECK(location_writes >= 5);  // 3 initial, the move to the workplace, the timeout to unknown
}
