// Per-frame cost of the perception monitor at 640x480 on one core (cv::setNumThreads(1)):
// the colour backend alone, the spatial reasoning alone, both together (the target
// is < 3 ms), and decoding a service response with RLE masks.
#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>

#include "auraplug/perception/segmenter.hpp"
#include "auraplug/perception/tracker.hpp"
#include "auraplug/perception/wire.hpp"
#include "../../unit/plugins/monitors/perception/synthetic_scene.hpp"

using namespace aura::perception;
using namespace aura::perception::test;

namespace {

// Two tables, two bottles (one moving), a cup and an arm over the right table.
cv::Mat frame_at(int k) {
  return draw(make_scene({{150 + (k % 20) * 15, 300}, {540, 300}}, {{120, 400}}, cv::Rect(470, 0, 50, 260)));
}

void one_core() { cv::setNumThreads(1); }

void BM_ColorSegment(benchmark::State& state) {
  one_core();
  ColorSegmenter segmenter(parse_config(two_table_config()).color);
  const cv::Mat frame = frame_at(3);
  for (auto _ : state) benchmark::DoNotOptimize(segmenter.segment(frame));
}
BENCHMARK(BM_ColorSegment)->Unit(benchmark::kMillisecond);

void BM_Assign(benchmark::State& state) {
  one_core();
  const PerceptionConfig config = parse_config(two_table_config());
  ColorSegmenter segmenter(config.color);
  std::vector<std::vector<Detection>> frames;
  for (int k = 0; k < 20; ++k) frames.push_back(segmenter.segment(frame_at(k)));
  SceneTracker tracker(config);
  std::uint64_t n = 0;
  for (auto _ : state) {
    ++n;
    benchmark::DoNotOptimize(tracker.update(frames[n % frames.size()], static_cast<std::int64_t>(n) * 33'000'000, n));
  }
}
BENCHMARK(BM_Assign)->Unit(benchmark::kMillisecond);

void BM_ColorSegmentAndAssign(benchmark::State& state) {
  one_core();
  const PerceptionConfig config = parse_config(two_table_config());
  ColorSegmenter segmenter(config.color);
  SceneTracker tracker(config);
  std::vector<cv::Mat> frames;
  for (int k = 0; k < 20; ++k) frames.push_back(frame_at(k));
  std::uint64_t n = 0;
  for (auto _ : state) {
    ++n;
    const auto detections = segmenter.segment(frames[n % frames.size()]);
    benchmark::DoNotOptimize(tracker.update(detections, static_cast<std::int64_t>(n) * 33'000'000, n));
  }
}
BENCHMARK(BM_ColorSegmentAndAssign)->Unit(benchmark::kMillisecond);

void BM_DecodeRleResponse(benchmark::State& state) {
  one_core();
  ColorSegmenter segmenter(parse_config(two_table_config()).color);
  const cv::Mat frame = frame_at(3);
  nlohmann::json detections = nlohmann::json::array();
  for (const Detection& d : segmenter.segment(frame)) {
    cv::Mat full = cv::Mat::zeros(frame.size(), CV_8UC1);
    d.mask.bits.copyTo(full(d.mask.box));
    const Rle rle = rle_encode(full);
    detections.push_back({{"label", d.label}, {"score", 0.9},
                          {"mask", {{"format", "rle"}, {"size", {rle.height, rle.width}}, {"counts", rle_counts_to_string(rle.counts)}}}});
  }
  const std::string body = nlohmann::json{{"detections", detections}}.dump();
  for (auto _ : state) benchmark::DoNotOptimize(decode_response(body, frame.size(), 0.0));
}
BENCHMARK(BM_DecodeRleResponse)->Unit(benchmark::kMillisecond);

}  // namespace
