// Request building with a 640x480 frame (resize, JPEG encode, base64) and cache-key hashing.
#include <benchmark/benchmark.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "aura/model/chat_request.hpp"
#include "aura/model/codec.hpp"
#include "aura/model/response_cache.hpp"

namespace {

cv::Mat camera_like_frame() {
  cv::Mat frame(480, 640, CV_8UC3);
  cv::randu(frame, cv::Scalar(0, 0, 0), cv::Scalar(255, 255, 255));
  cv::GaussianBlur(frame, frame, cv::Size(7, 7), 2.0);  // noise smoothed to camera-like texture
  cv::rectangle(frame, {100, 100}, {300, 260}, cv::Scalar(30, 160, 220), -1);
  return frame;
}

nlohmann::json request_with_frame(const cv::Mat& frame, int max_side) {
  return aura::model::ChatRequest()
      .system("You track the hand layup SOP and report the state as JSON.")
      .user("Current frame:")
      .image(frame, {max_side, 85})
      .json_schema("intent_state", nlohmann::json{{"type", "object"}})
      .body();
}

void BM_BuildRequest640x480(benchmark::State& state) {
  const cv::Mat frame = camera_like_frame();
  const int max_side = static_cast<int>(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(request_with_frame(frame, max_side));
}
BENCHMARK(BM_BuildRequest640x480)->Arg(640)->Arg(320)->Unit(benchmark::kMillisecond);

void BM_JpegEncode640x480(benchmark::State& state) {
  const cv::Mat frame = camera_like_frame();
  for (auto _ : state) benchmark::DoNotOptimize(aura::model::encode_jpeg(frame, {640, 85}));
}
BENCHMARK(BM_JpegEncode640x480)->Unit(benchmark::kMillisecond);

void BM_Base64Encode(benchmark::State& state) {
  const auto jpeg = aura::model::encode_jpeg(camera_like_frame(), {640, 85});
  for (auto _ : state) {
    benchmark::DoNotOptimize(aura::model::base64_encode(std::span<const std::uint8_t>(jpeg.data(), jpeg.size())));
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(jpeg.size()));
}
BENCHMARK(BM_Base64Encode)->Unit(benchmark::kMicrosecond);

void BM_CacheKeyOfImageRequest(benchmark::State& state) {
  nlohmann::json body = request_with_frame(camera_like_frame(), 640);
  body["model"] = "qwen2.5-vl-7b";
  body["temperature"] = 0.0;
  state.counters["body_bytes"] = static_cast<double>(body.dump().size());
  for (auto _ : state) benchmark::DoNotOptimize(aura::model::request_key(body));
}
BENCHMARK(BM_CacheKeyOfImageRequest)->Unit(benchmark::kMicrosecond);

void BM_Sha256(benchmark::State& state) {
  const std::string data(static_cast<std::size_t>(state.range(0)), 'x');
  for (auto _ : state) benchmark::DoNotOptimize(aura::model::sha256_hex(data));
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * state.range(0));
}
BENCHMARK(BM_Sha256)->Arg(1 << 10)->Arg(1 << 20)->Unit(benchmark::kMicrosecond);

}  // namespace
