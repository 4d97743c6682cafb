// A pose service for tests: a real HTTP server (Boost.Beast) on 127.0.0.1 and an ephemeral
// port. It base64-decodes and JPEG-decodes the frame it receives and answers from its
// pixels: a bright frame shows an open palm (hands) and a body whose keypoints sit at the
// frame's brightest column; a dark frame shows nobody. Or it fails, per the mode.
#pragma once

#include <atomic>
#include <string>
#include <thread>

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "hand_model.hpp"

namespace aura::test {

enum class PoseServerMode { ok, http_500, not_json };

class PoseServer {
 public:
  explicit PoseServer(PoseServerMode mode = PoseServerMode::ok) : mode_(mode), acceptor_(io_) {
    namespace ip = boost::asio::ip;
    const ip::tcp::endpoint endpoint(ip::make_address("127.0.0.1"), 0);
    acceptor_.open(endpoint.protocol());
    acceptor_.bind(endpoint);
    acceptor_.listen();
    port_ = acceptor_.local_endpoint().port();
    thread_ = std::thread([this] { serve(); });
  }
  ~PoseServer() {
    stopping_ = true;
    boost::system::error_code ec;
    boost::asio::ip::tcp::socket poke(io_);
    poke.connect({boost::asio::ip::make_address("127.0.0.1"), port_}, ec);
    thread_.join();
  }
  PoseServer(const PoseServer&) = delete;
  PoseServer& operator=(const PoseServer&) = delete;

  std::string url() const { return "http://127.0.0.1:" + std::to_string(port_) + "/pose"; }
  int requests() const { return requests_; }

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

  void serve() {
    namespace http = boost::beast::http;
    while (!stopping_) {
      boost::asio::ip::tcp::socket socket(io_);
      boost::system::error_code ec;
      acceptor_.accept(socket, ec);
      if (ec || stopping_) continue;
      boost::beast::flat_buffer buffer;
      http::request<http::string_body> request;
      http::read(socket, buffer, request, ec);
      if (ec) continue;
      ++requests_;
      http::response<http::string_body> response{http::status::ok, request.version()};
      response.set(http::field::content_type, "application/json");
      try {
        response.body() = answer(request.body());
      } catch (const std::exception& e) {
        response.result(http::status::bad_request);
        response.body() = std::string("{\"error\": \"") + e.what() + "\"}";
      }
      if (mode_ == PoseServerMode::http_500) {
        response.result(http::status::internal_server_error);
        response.body() = R"({"error": "model not loaded"})";
      } else if (mode_ == PoseServerMode::not_json) {
        response.body() = "<html>oops</html>";
      }
      response.prepare_payload();
      http::write(socket, response, ec);
      socket.shutdown(boost::asio::ip::tcp::socket::shutdown_both, ec);
    }
  }

  PoseServerMode mode_;
  boost::asio::io_context io_;
  boost::asio::ip::tcp::acceptor acceptor_;
  unsigned short port_ = 0;
  std::atomic<bool> stopping_{false};
  std::atomic<int> requests_{0};
  std::thread thread_;
};

}  // namespace aura::test
