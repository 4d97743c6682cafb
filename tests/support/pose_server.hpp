// A pose service for tests: a real HTTP server (json_post_server.hpp) on 127.0.0.1 and an
// ephemeral port. It base64-decodes and JPEG-decodes the frame it receives and answers from its
// pixels: a bright frame shows an open palm (hands) and a body whose keypoints sit at the
// frame's brightest column; a dark frame shows nobody. Or it fails, per the mode.
#pragma once

#include <algorithm>
#include <string>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "hand_model.hpp"
#include "json_post_server.hpp"

namespace aura::test {

enum class PoseServerMode { ok, http_500, not_json };

class PoseServer {
 public:
  explicit PoseServer(PoseServerMode mode = PoseServerMode::ok)
      : mode_(mode), server_([this](const std::string& body) { return respond(body); }) {}

  std::string url() const { return server_.url("/pose"); }
  int requests() const { return server_.requests(); }

 private:
  static std::string base64_decode(const std::string& in) {
    std::string out;
    int bits = 0, value = 0;
    for (char c : in) {
      int d;
      if (c >= 'A' && c <= 'Z') d = c - 'A';
      else if (c >= 'a' && c <= 'z') d = c - 'a' + 26;
      else if (c >= '0' && c <= '9') d = c - '0' + 52;
      else if (c == '+') d = 62;
      else if (c == '/') d = 63;
      else continue;
      value = (value << 6) | d;
      bits += 6;
      if (bits >= 8) {
        bits -= 8;
        out += static_cast<char>((value >> bits) & 0xff);
      }
    }
    return out;
  }

  std::string answer(const std::string& body) {
    const auto request = nlohmann::json::parse(body);
    const std::string jpeg = base64_decode(request.at("image").at("data").get<std::string>());
    const cv::Mat image = cv::imdecode(cv::Mat(1, static_cast<int>(jpeg.size()), CV_8UC1, const_cast<char*>(jpeg.data())),
                                       cv::IMREAD_GRAYSCALE);
    if (image.empty()) throw std::runtime_error("not a JPEG");
    if (image.cols != request.at("width").get<int>() || image.rows != request.at("height").get<int>())
      throw std::runtime_error("size mismatch");
    nlohmann::json out = {{"hands", nlohmann::json::array()}, {"bodies", nlohmann::json::array()}};
    if (cv::mean(image)[0] < 60) return out.dump();
    cv::Point brightest;
    cv::Mat column_sums;
    cv::reduce(image, column_sums, 0, cv::REDUCE_SUM, CV_64F);
    cv::minMaxLoc(column_sums, nullptr, nullptr, nullptr, &brightest);
    const auto want = request.at("want");
    if (std::find(want.begin(), want.end(), "hands") != want.end())
      out["hands"].push_back(hand_json(make_hand(open_palm())));
    if (std::find(want.begin(), want.end(), "bodies") != want.end()) {
      nlohmann::json keypoints = nlohmann::json::array();
      for (int k = 0; k < 5; ++k) keypoints.push_back({brightest.x, 20 + 10 * k, 0.9});
      out["bodies"].push_back({{"keypoints", keypoints}});
    }
    return out.dump();
  }

  JsonPostServer::Answer respond(const std::string& body) {
    if (mode_ == PoseServerMode::http_500) return {500, R"({"error": "model not loaded"})", {}};
    if (mode_ == PoseServerMode::not_json) return {200, "<html>oops</html>", {}};
    return {200, answer(body), {}};
  }

  PoseServerMode mode_;
  JsonPostServer server_;  // last: its thread may call respond() once it exists
};

}  // namespace aura::test
