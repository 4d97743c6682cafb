// Spatial reasoning end to end on drawn frames: colour backend -> SceneTracker, checked
// frame by frame (location and the rule that decided it).
#include <catch2/catch.hpp>

#include "auraplug/perception/config.hpp"
#include "auraplug/perception/segmenter.hpp"
#include "auraplug/perception/tracker.hpp"
#include "synthetic_scene.hpp"

using namespace aura::perception;
using namespace aura::perception::test;

namespace {

struct Pipeline {
  explicit Pipeline(const nlohmann::json& config)
      : parsed(parse_config(config)), segmenter(parsed.color), tracker(parsed) {}
  const SceneState& step(const Scene& scene) {
    const cv::Mat frame = draw(scene);
    ++sequence;
    return tracker.update(segmenter.segment(frame), static_cast<std::int64_t>(sequence) * 100'000'000, sequence);
  }
  PerceptionConfig parsed;
  ColorSegmenter segmenter;
  SceneTracker tracker;
  std::uint64_t sequence = 0;
};

struct Expected {
  int x;
  const char* location;
  Rule rule;
};

}  // namespace

TEST_CASE("Eq. 7: overlap ratio is the share of the object's mask inside the region's") {
  Mask object{{10, 10, 10, 10}, cv::Mat(10, 10, CV_8UC1, cv::Scalar(255))};
  Mask region{{15, 0, 100, 100}, cv::Mat(100, 100, CV_8UC1, cv::Scalar(255))};
  CHECK(overlap_ratio(object, 100, region) == Approx(0.5));
  region.bits(cv::Rect(0, 0, 100, 15)).setTo(0);  // region rows 0..14 cleared: object rows 10..14 leave it
  CHECK(overlap_ratio(object, 100, region) == Approx(0.25));
  CHECK(overlap_ratio(object, 0, region) == 0.0);
  CHECK(overlap_ratio(Mask{}, 0, region) == 0.0);
}

TEST_CASE("the first frame labels the table holding the most object centroids as storage") {
  SECTION("bottles on the right table") {
    Pipeline p(two_table_config());
    const auto& s = p.step(make_scene({{450, 300}, {540, 300}}, {{150, 300}}));
    REQUIRE(s.regions.at("storage_area").initialized);
    CHECK(s.regions.at("storage_area").centroid.x == Approx(489.5).margin(1));
    CHECK(s.regions.at("workplace").centroid.x == Approx(149.5).margin(1));
    CHECK(s.objects.at("resin_bottle").location == "storage_area");
    CHECK(s.objects.at("mixing_cup").location == "workplace");
  }
  SECTION("bottles on the left table") {
    Pipeline p(two_table_config());
    const auto& s = p.step(make_scene({{100, 300}, {200, 300}}, {{450, 300}}));
    CHECK(s.regions.at("storage_area").centroid.x == Approx(149.5).margin(1));
    CHECK(s.objects.at("hardener_bottle").location == "storage_area");
    CHECK(s.objects.at("mixing_cup").location == "workplace");
  }
}

TEST_CASE("a bottle carried from storage to the workplace: location and deciding rule per frame") {
  Pipeline p(two_table_config());
  // Storage is the right table (x 380..599), the workplace the left one (x 40..259);
  // bottles are 24 px wide; min_overlap 0.6, proximity_max_px 40.
  const std::vector<Expected> script = {
      {450, "storage_area", Rule::overlap},    // fully on storage
      {392, "storage_area", Rule::overlap},    // box 380..403: still fully on it
      {385, "storage_area", Rule::overlap},    // 17/24 = 0.71 on it
      {382, "storage_area", Rule::centroid},   // 14/24 = 0.58 < 0.6, centroid 381.5 inside
      {376, "storage_area", Rule::proximity},  // 8/24, centroid 4.5 px outside
      {350, "storage_area", Rule::proximity},  // over the floor, 30.5 px from storage
      {320, "storage_area", Rule::hold},       // 60 px from both: last definitive kept
      {290, "workplace", Rule::proximity},     // 30.5 px from the workplace edge
      {262, "workplace", Rule::proximity},     // 10/24 on it, centroid outside
      {257, "workplace", Rule::overlap},       // 15/24 = 0.625
      {150, "workplace", Rule::overlap}};
  for (std::size_t i = 0; i < script.size(); ++i) {
    const Expected& e = script[i];
    const auto& s = p.step(make_scene({{e.x, 300}, {540, 300}}));
    INFO("frame " << i << " bottle x " << e.x);
    const ObjectState& resin = s.objects.at("resin_bottle");
    CHECK(resin.visible);
    CHECK(resin.location == e.location);
    CHECK(to_string(resin.rule) == std::string(to_string(e.rule)));
    CHECK(resin.centroid.x == Approx(e.x - 0.5).margin(0.01));
    const ObjectState& hardener = s.objects.at("hardener_bottle");
    CHECK(hardener.location == "storage_area");
    CHECK(hardener.rule == Rule::overlap);
    CHECK(hardener.overlap == Approx(1.0));
  }
  // The overlap value is the mask ratio of Eq. 7 for the frame that decided it.
  const auto& s = p.step(make_scene({{385, 300}, {540, 300}}));
  CHECK(s.objects.at("resin_bottle").overlap == Approx(17.0 / 24.0).margin(1e-6));
  CHECK(s.objects.at("resin_bottle").overlap_region == "storage_area");
}

TEST_CASE("an arm passing over a bottle: partial occlusion still assigns, full occlusion holds") {
  Pipeline p(two_table_config());
  const cv::Point resin{450, 300}, hardener{540, 300};  // hardener box y 275..324
  struct Frame {
    int arm_bottom;  // arm x 520..569 from y 0 to arm_bottom (0 = no arm)
    bool hardener_visible;
    Rule rule;
  };
  const std::vector<Frame> script = {{0, true, Rule::overlap},    {150, true, Rule::overlap},
                                     {290, true, Rule::overlap},  // top 15 px covered
                                     {340, false, Rule::occlusion_hold}, {420, false, Rule::occlusion_hold},
                                     {480, false, Rule::occlusion_hold},  // the arm splits the table in two
                                     {300, true, Rule::overlap},  {0, true, Rule::overlap}};
  for (std::size_t i = 0; i < script.size(); ++i) {
    Scene scene = make_scene({resin, hardener});
    if (script[i].arm_bottom > 0) scene.arm = cv::Rect(520, 0, 50, script[i].arm_bottom);
    const auto& s = p.step(scene);
    INFO("frame " << i << " arm to y " << script[i].arm_bottom);
    const ObjectState& h = s.objects.at("hardener_bottle");
    CHECK(h.visible == script[i].hardener_visible);
    CHECK(h.location == "storage_area");
    CHECK(to_string(h.rule) == std::string(to_string(script[i].rule)));
    // The storage table keeps its identity and full extent although the arm cuts it.
    const RegionState& storage = s.regions.at("storage_area");
    CHECK(storage.centroid.x == Approx(489.5).margin(1.0));
    CHECK(storage.area == Approx(220.0 * 240.0).epsilon(0.01));
    CHECK(s.objects.at("resin_bottle").location == "storage_area");
  }
}

TEST_CASE("an object unseen for longer than occlusion_timeout_s becomes unknown") {
  nlohmann::json config = two_table_config();
  config["occlusion_timeout_s"] = 0.45;  // frames are 100 ms apart
  Pipeline p(config);
  const Scene visible = make_scene({{450, 300}, {540, 300}});
  Scene hidden = visible;
  hidden.arm = cv::Rect(520, 0, 50, 400);
  CHECK(p.step(visible).objects.at("hardener_bottle").rule == Rule::overlap);  // seen at t = 0.1 s
  for (int k = 1; k <= 4; ++k) {
    const auto& h = p.step(hidden).objects.at("hardener_bottle");  // t = 0.2 .. 0.5 s
    INFO("hidden frame " << k);
    CHECK(h.rule == Rule::occlusion_hold);
    CHECK(h.location == "storage_area");
  }
  for (int k = 5; k <= 6; ++k) {
    const auto& h = p.step(hidden).objects.at("hardener_bottle");  // 0.5 s, 0.6 s unseen
    CHECK(h.rule == Rule::timeout);
    CHECK(h.location == "unknown");
  }
  const auto& back = p.step(visible).objects.at("hardener_bottle");
  CHECK(back.rule == Rule::overlap);
  CHECK(back.location == "storage_area");
}

TEST_CASE("two identical bottles crossing keep their identities by position continuity") {
  SECTION("on separate lanes") {
    Pipeline p(two_table_config());
    for (int k = 0; k <= 23; ++k) {
      const int resin_x = 100 + 20 * k, hardener_x = 560 - 20 * k;  // swap sides
      const auto& s = p.step(make_scene({{resin_x, 260}, {hardener_x, 380}}, {{150, 420}}));
      INFO("frame " << k);
      CHECK(s.objects.at("resin_bottle").centroid.x == Approx(resin_x - 0.5).margin(0.01));
      CHECK(s.objects.at("hardener_bottle").centroid.x == Approx(hardener_x - 0.5).margin(0.01));
    }
    const auto& s = p.tracker.state();
    CHECK(s.regions.at("storage_area").centroid.x == Approx(149.5).margin(1));  // 2 centroids vs 1
    CHECK(s.objects.at("resin_bottle").location == "workplace");
    CHECK(s.objects.at("hardener_bottle").location == "storage_area");
  }
  SECTION("through each other: merged into one blob for two frames") {
    Pipeline p(two_table_config());
    for (int k = 0; k <= 17; ++k) {
      const int resin_x = 150 + 20 * k, hardener_x = 490 - 20 * k;
      const auto& s = p.step(make_scene({{resin_x, 300}, {hardener_x, 300}}, {{100, 400}}));
      INFO("frame " << k);
      const bool merged = std::abs(resin_x - hardener_x) < kBottleSize.width;
      const ObjectState& resin = s.objects.at("resin_bottle");
      const ObjectState& hardener = s.objects.at("hardener_bottle");
      if (merged) {
        CHECK(resin.visible != hardener.visible);  // one takes the blob, the other is held
        CHECK((resin.visible ? hardener : resin).rule == Rule::occlusion_hold);
      } else {
        CHECK(resin.centroid.x == Approx(resin_x - 0.5).margin(0.01));
        CHECK(hardener.centroid.x == Approx(hardener_x - 0.5).margin(0.01));
      }
    }
    // Storage is the left table (resin and cup started there); the bottles swapped sides.
    CHECK(p.tracker.state().regions.at("storage_area").centroid.x == Approx(149.5).margin(1));
    CHECK(p.tracker.state().objects.at("resin_bottle").location == "workplace");
    CHECK(p.tracker.state().objects.at("hardener_bottle").location == "storage_area");
  }
}

TEST_CASE("regions are re-identified by nearest neighbour when the view shifts") {
  Pipeline p(two_table_config());
  p.step(make_scene({{450, 300}, {540, 300}}));
  const double storage_x = p.tracker.state().regions.at("storage_area").centroid.x;
  const Scene shifted = make_scene({{475, 312}, {565, 312}}, {}, std::nullopt,
                                    {kLeftTable + cv::Point(25, 12), kRightTable + cv::Point(25, 12)});
  const auto& s = p.step(shifted);
  CHECK(s.regions.at("storage_area").centroid.x == Approx(storage_x + 25).margin(1));
  CHECK(s.regions.at("workplace").centroid.x == Approx(149.5 + 25).margin(1));
  CHECK(s.objects.at("resin_bottle").location == "storage_area");
}

TEST_CASE("a region not seen keeps its last mask; objects on it keep their assignment") {
  Pipeline p(two_table_config());
  p.step(make_scene({{450, 300}, {150, 300}}, {{150, 400}}));
  // Resin is the leftmost bottle; the left table holds two centroids, so it is storage.
  CHECK(p.tracker.state().objects.at("resin_bottle").location == "storage_area");
  CHECK(p.tracker.state().regions.at("storage_area").centroid.x == Approx(149.5).margin(1));
  // The left table disappears from view (e.g. covered); the bottle on it is still seen.
  const auto& s = p.step(make_scene({{450, 300}, {150, 300}}, {{150, 400}}, std::nullopt, {kRightTable}));
  CHECK_FALSE(s.regions.at("storage_area").visible);
  CHECK(s.regions.at("storage_area").initialized);
  CHECK(s.regions.at("workplace").visible);
  CHECK(s.objects.at("resin_bottle").location == "storage_area");
  CHECK(s.objects.at("resin_bottle").rule == Rule::overlap);
}

TEST_CASE("the tracker is deterministic") {
  auto run = [] {
    Pipeline p(two_table_config());
    std::vector<std::string> trace;
    for (int k = 0; k < 12; ++k) {
      const auto& s = p.step(make_scene({{450 - 25 * k, 300}, {540, 300}}));
      for (const auto& [id, o] : s.objects)
        trace.push_back(id + o.location + to_string(o.rule) + std::to_string(o.overlap));
    }
    return trace;
  };
  CHECK(run() == run());
}
