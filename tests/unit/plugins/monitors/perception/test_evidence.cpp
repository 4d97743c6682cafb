// Evidence: the patch shape the world model parses, changes only, periodic full refresh,
// and the trace from an assignment back to its mask.
#include <catch2/catch.hpp>

#include "auraplug/perception/evidence.hpp"
#include "auraplug/perception/segmenter.hpp"
#include "auraplug/perception/wire.hpp"
#include "synthetic_scene.hpp"

using namespace aura::perception;
using namespace aura::perception::test;

namespace {

struct Run {
  explicit Run(nlohmann::json config, int refresh)
      : parsed(parse_config(config)), segmenter(parsed.color), tracker(parsed), evidence(refresh) {}
  std::optional<nlohmann::json> step(const Scene& scene) {
    ++sequence;
    const auto& s = tracker.update(segmenter.segment(draw(scene)), static_cast<std::int64_t>(sequence) * 100'000'000, sequence);
    return evidence.build(s);
  }
  PerceptionConfig parsed;
  ColorSegmenter segmenter;
  SceneTracker tracker;
  EvidenceBuilder evidence;
  std::uint64_t sequence = 0;
};

}  // namespace

TEST_CASE("the first patch is full, later ones carry only changes") {
  Run run(two_table_config(), 0);
  const auto first = run.step(make_scene({{450, 300}, {540, 300}}, {{150, 300}}));
  REQUIRE(first);
  CHECK((*first)["objects"] == nlohmann::json::parse(R"({"hardener_bottle": {"location": "storage_area"},
      "mixing_cup": {"location": "workplace"}, "resin_bottle": {"location": "storage_area"}})"));
  const auto& x = (*first)["x-perception"];
  CHECK(x["full"] == true);
  CHECK(x["frame"] == 1);
  CHECK(x["regions"].size() == 2);
  CHECK(x["objects"]["resin_bottle"]["rule"] == "overlap");
  CHECK(x["objects"]["resin_bottle"]["overlap"] == 1.0);
  CHECK(x["objects"]["resin_bottle"]["region"] == "storage_area");
  // The lowest score of the objects in the patch: the round cup fills less of its box.
  CHECK(x["objects"]["resin_bottle"]["score"] == 1.0);
  CHECK(x["objects"]["mixing_cup"]["score"].get<double>() < 0.9);
  CHECK((*first)["confidence"] == x["objects"]["mixing_cup"]["score"]);

  // Nothing moved: no patch at all.
  CHECK_FALSE(run.step(make_scene({{450, 300}, {540, 300}}, {{150, 300}})));
  // The bottle slides within storage: still no change in location or rule.
  CHECK_FALSE(run.step(make_scene({{440, 300}, {540, 300}}, {{150, 300}})));
  // Onto the edge: rule changes (x-perception), location does not ("objects" absent).
  const auto edge = run.step(make_scene({{376, 300}, {540, 300}}, {{150, 300}}));
  REQUIRE(edge);
  CHECK_FALSE(edge->contains("objects"));
  CHECK((*edge)["x-perception"]["full"] == false);
  CHECK((*edge)["x-perception"]["objects"].size() == 1);
  CHECK((*edge)["x-perception"]["objects"]["resin_bottle"]["rule"] == "proximity");
  CHECK((*edge)["x-perception"]["objects"]["resin_bottle"]["distance_px"] == 4.5);
  // Onto the workplace: location change for resin only.
  const auto moved = run.step(make_scene({{150, 260}, {540, 300}}, {{150, 350}}));
  REQUIRE(moved);
  CHECK((*moved)["objects"] == nlohmann::json::parse(R"({"resin_bottle": {"location": "workplace"}})"));
}

TEST_CASE("a full refresh comes every full_refresh_frames frames") {
  Run run(two_table_config(), 3);
  const Scene still = make_scene({{450, 300}, {540, 300}});
  std::vector<bool> full;
  for (int k = 0; k < 7; ++k) {
    const auto patch = run.step(still);
    full.push_back(patch && (*patch)["x-perception"]["full"] == true);
    if (patch) CHECK(patch->contains("objects"));
  }
  CHECK(full == std::vector<bool>{true, false, false, true, false, false, true});
}

TEST_CASE("occlusion and timeout are visible in the evidence") {
  nlohmann::json config = two_table_config();
  config["occlusion_timeout_s"] = 0.25;
  Run run(config, 0);
  run.step(make_scene({{450, 300}, {540, 300}}));
  const auto covered = run.step(make_scene({{450, 300}, {540, 300}}, {}, cv::Rect(520, 0, 50, 400)));
  REQUIRE(covered);
  CHECK_FALSE(covered->contains("objects"));  // location retained
  const auto& h = (*covered)["x-perception"]["objects"]["hardener_bottle"];
  CHECK(h["rule"] == "occlusion_hold");
  CHECK(h["visible"] == false);
  CHECK(h["region"] == "storage_area");
  CHECK(h["overlap"] == 1.0);  // from the last frame it was seen
  run.step(make_scene({{450, 300}, {540, 300}}, {}, cv::Rect(520, 0, 50, 400)));
  const auto timed_out = run.step(make_scene({{450, 300}, {540, 300}}, {}, cv::Rect(520, 0, 50, 400)));
  REQUIRE(timed_out);
  CHECK((*timed_out)["objects"]["hardener_bottle"]["location"] == "unknown");
  CHECK((*timed_out)["x-perception"]["objects"]["hardener_bottle"]["rule"] == "timeout");
}

TEST_CASE("an assignment traces back to its mask") {
  Run run(two_table_config(), 0);
  const auto patch = run.step(make_scene({{385, 300}, {540, 300}}));
  REQUIRE(patch);
  const auto& resin = (*patch)["x-perception"]["objects"]["resin_bottle"];
  CHECK(resin["box"] == nlohmann::json({373, 275, 24, 50}));
  const auto& mask = resin["mask"];
  const Rle rle{mask["size"][0].get<int>(), mask["size"][1].get<int>(),
                rle_counts_from_string(mask["counts"].get<std::string>())};
  const cv::Mat bits = rle_decode(rle);
  CHECK(bits.size() == cv::Size(24, 50));
  CHECK(cv::countNonZero(bits) == 24 * 50);
  // Recompute Eq. 7 from the two masks in the evidence.
  const auto& storage = (*patch)["x-perception"]["regions"]["storage_area"];
  const Rle region_rle{storage["mask"]["size"][0].get<int>(), storage["mask"]["size"][1].get<int>(),
                       rle_counts_from_string(storage["mask"]["counts"].get<std::string>())};
  const Mask object_mask{cv::Rect(373, 275, 24, 50), bits};
  const Mask region_mask{cv::Rect(storage["box"][0].get<int>(), storage["box"][1].get<int>(),
                                  storage["box"][2].get<int>(), storage["box"][3].get<int>()),
                         rle_decode(region_rle)};
  CHECK(intersection_area(object_mask, region_mask) / (24.0 * 50.0) == Approx(resin["overlap"].get<double>()).margin(1e-4));
  CHECK(resin["overlap"].get<double>() == Approx(17.0 / 24.0).margin(1e-4));
}
