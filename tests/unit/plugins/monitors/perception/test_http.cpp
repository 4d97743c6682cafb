// The HTTP segmentation backend against a real local server (see segmentation_server.hpp).
#include <catch2/catch.hpp>

#include "auraplug/perception/config.hpp"
#include "auraplug/perception/segmenter.hpp"
#include "auraplug/perception/tracker.hpp"
#include "segmentation_server.hpp"
#include "synthetic_scene.hpp"

using namespace aura::perception;
using namespace aura::perception::test;

namespace {

nlohmann::json http_config(const std::string& url, double timeout_s = 5.0) {
  nlohmann::json c = two_table_config();
  c.erase("color");
  c["backend"] = "http";
  c["http"] = {{"url", url}, {"timeout_s", timeout_s}, {"jpeg_quality", 95}};
  return c;
}

}  // namespace

TEST_CASE("the HTTP backend feeds the same assignments as the colour backend, for every mask encoding") {
  const ServerMode mode = GENERATE(ServerMode::rle_string, ServerMode::rle_array, ServerMode::png_full, ServerMode::png_box);
  SegmentationServer server(mode);
  const PerceptionConfig config = parse_config(http_config(server.url()));
  HttpSegmenter segmenter(config.http);
  SceneTracker tracker(config);
  struct Step {
    int x;
    const char* location;
    Rule rule;
  };
  const std::vector<Step> script = {{450, "storage_area", Rule::overlap},
                                    {376, "storage_area", Rule::proximity},
                                    {320, "storage_area", Rule::hold},
                                    {290, "workplace", Rule::proximity},
                                    {150, "workplace", Rule::overlap}};
  std::uint64_t sequence = 0;
  for (const auto& step : script) {
    const cv::Mat frame = draw(make_scene({{step.x, 300}, {540, 300}}, {{520, 400}}));
    const auto detections = segmenter.segment(frame);
    CHECK(detections.size() == 5);  // two tables, two bottles, one cup
    ++sequence;
    const auto& s = tracker.update(detections, static_cast<std::int64_t>(sequence) * 100'000'000, sequence);
    INFO("mode " << static_cast<int>(mode) << " bottle x " << step.x);
    CHECK(s.objects.at("resin_bottle").location == step.location);
    CHECK(to_string(s.objects.at("resin_bottle").rule) == std::string(to_string(step.rule)));
    CHECK(s.objects.at("resin_bottle").centroid.x == Approx(step.x - 0.5).margin(1.0));
    CHECK(s.objects.at("mixing_cup").location == "storage_area");
  }
  CHECK(server.requests() == static_cast<int>(script.size()));
  // Prompts default to the configured region and object labels.
  CHECK(server.last_prompts() == std::vector<std::string>{"table", "bottle", "cup"});
}

TEST_CASE("HTTP backend failures are SegmentationErrors that say what went wrong") {
  const cv::Mat frame = draw(make_scene({{450, 300}}));
  auto error_of = [&](ServerMode mode, double timeout_s) {
    SegmentationServer server(mode);
    HttpSegmenter segmenter(parse_config(http_config(server.url(), timeout_s)).http);
    try {
      segmenter.segment(frame);
    } catch (const SegmentationError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  CHECK_THAT(error_of(ServerMode::http_500, 5.0), Catch::Contains("HTTP 500") && Catch::Contains("model not loaded"));
  CHECK_THAT(error_of(ServerMode::not_json, 5.0), Catch::Contains("bad response") && Catch::Contains("not JSON"));
  CHECK_THAT(error_of(ServerMode::slow, 0.2), Catch::Contains("imeout") || Catch::Contains("timed out"));
}

TEST_CASE("a service that is not there is an error, not a crash") {
  std::string url;
  {
    SegmentationServer server(ServerMode::rle_string);
    url = server.url();
  }  // closed: the port is free again
  HttpSegmenter segmenter(parse_config(http_config(url, 1.0)).http);
  CHECK_THROWS_AS(segmenter.segment(draw(make_scene({{450, 300}}))), SegmentationError);
}
