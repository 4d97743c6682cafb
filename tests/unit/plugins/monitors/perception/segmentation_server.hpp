// A segmentation service for tests: a real HTTP server (json_post_server.hpp) on 127.0.0.1
// and an ephemeral port, speaking the wire format of auraplug/perception/wire.hpp. It decodes the
// JPEG it receives and segments it by the HSV ranges of the synthetic palette, so what it
// answers depends on the pixels sent; the mask encoding (or a failure) is chosen per test.
#pragma once

#include <chrono>
#include <mutex>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "auraplug/perception/wire.hpp"
#include "json_post_server.hpp"
#include "synthetic_scene.hpp"

namespace aura::perception::test {

enum class ServerMode { rle_string, rle_array, png_full, png_box, http_500, not_json, slow };

class SegmentationServer {
 public:
  explicit SegmentationServer(ServerMode mode)
      : mode_(mode), server_([this](const std::string& body) { return respond(body); }) {}

  std::string url() const { return server_.url("/segment"); }
  int requests() const { return server_.requests(); }
  std::vector<std::string> last_prompts() const {
    std::lock_guard lock(mutex_);
    return last_prompts_;
  }

 private:
  aura::test::JsonPostServer::Answer respond(const std::string& body) {
    if (mode_ == ServerMode::http_500) return {500, R"({"error": "model not loaded"})", {}};
    if (mode_ == ServerMode::not_json) return {200, "<html>oops</html>", {}};
    return {200, answer(body), std::chrono::milliseconds(mode_ == ServerMode::slow ? 600 : 0)};
  }

  std::string answer(const std::string& body) {
    const auto request = nlohmann::json::parse(body);
    const std::string jpeg = base64_decode(request.at("image").at("data").get<std::string>());
    const cv::Mat image = cv::imdecode(cv::Mat(1, static_cast<int>(jpeg.size()), CV_8UC1, const_cast<char*>(jpeg.data())),
                                       cv::IMREAD_COLOR);
    if (image.empty()) throw std::runtime_error("image is not a JPEG");
    const auto prompts = request.at("prompts").get<std::vector<std::string>>();
    {
      std::lock_guard lock(mutex_);
      last_prompts_ = prompts;
    }
    cv::Mat hsv;
    cv::cvtColor(image, hsv, cv::COLOR_BGR2HSV);
    const nlohmann::json palette = color_settings()["labels"];
    nlohmann::json detections = nlohmann::json::array();
    for (const auto& prompt : prompts) {
      if (!palette.contains(prompt)) continue;
      const auto& range = palette[prompt]["ranges"][0];
      cv::Mat mask, labels, stats, centroids;
      cv::inRange(hsv, cv::Scalar(range["lo"][0], range["lo"][1], range["lo"][2]),
                  cv::Scalar(range["hi"][0], range["hi"][1], range["hi"][2]), mask);
      cv::morphologyEx(mask, mask, cv::MORPH_OPEN, cv::getStructuringElement(cv::MORPH_RECT, {5, 5}));
      const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids);
      for (int k = 1; k < n; ++k) {
        if (stats.at<int>(k, cv::CC_STAT_AREA) < 100) continue;
        const cv::Rect box(stats.at<int>(k, 0), stats.at<int>(k, 1), stats.at<int>(k, 2), stats.at<int>(k, 3));
        const cv::Mat component = labels == k;
        nlohmann::json det = {{"label", prompt}, {"score", 0.95}, {"box", {box.x, box.y, box.width, box.height}}};
        det["mask"] = encode(component, box);
        detections.push_back(std::move(det));
      }
    }
    return nlohmann::json{{"detections", detections}}.dump();
  }

  nlohmann::json encode(const cv::Mat& full, const cv::Rect& box) const {
    auto png = [](const cv::Mat& m) {
      std::vector<std::uint8_t> bytes;
      cv::imencode(".png", m, bytes);
      return base64_encode(std::string(bytes.begin(), bytes.end()));
    };
    const Rle rle = rle_encode(full);
    switch (mode_) {
      case ServerMode::rle_array: return {{"format", "rle"}, {"size", {rle.height, rle.width}}, {"counts", rle.counts}};
      case ServerMode::png_full: return {{"format", "png"}, {"data", png(full)}};
      case ServerMode::png_box: return {{"format", "png"}, {"data", png(full(box))}};
      default:
        return {{"format", "rle"}, {"size", {rle.height, rle.width}}, {"counts", rle_counts_to_string(rle.counts)}};
    }
  }

  ServerMode mode_;
  mutable std::mutex mutex_;
  std::vector<std::string> last_prompts_;
  aura::test::JsonPostServer server_;  // last: its thread may call respond() once it exists
};

}  // namespace aura::perception::test
