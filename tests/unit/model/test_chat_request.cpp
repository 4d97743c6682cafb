#include <catch2/catch.hpp>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "aura/model/chat_request.hpp"
#include "aura/model/codec.hpp"
#include "aura/model/errors.hpp"

using aura::model::ChatRequest;
using aura::model::ImageOptions;
using aura::model::ModelError;
using nlohmann::json;

namespace {

cv::Mat test_pattern(int width, int height) {
  cv::Mat image(height, width, CV_8UC3);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) image.at<cv::Vec3b>(y, x) = cv::Vec3b(x % 256, y % 256, (x + y) % 256);
  cv::circle(image, {width / 2, height / 2}, std::min(width, height) / 4, {0, 0, 255}, -1);
  return image;
}

cv::Mat decode_data_url(const std::string& url) {
  const std::string prefix = "data:image/jpeg;base64,";
  REQUIRE(url.rfind(prefix, 0) == 0);
  const auto bytes = aura::model::base64_decode(url.substr(prefix.size()));
  REQUIRE(bytes.has_value());
  return cv::imdecode(*bytes, cv::IMREAD_COLOR);
}

}  // namespace

TEST_CASE("a text-only request has string contents and no extra fields", "[model][request]") {
  const json body = ChatRequest().system("You follow an SOP.").user("What happens next?").body();
  CHECK(body == json{{"messages",
                      {{{"role", "system"}, {"content", "You follow an SOP."}},
                       {{"role", "user"}, {"content", "What happens next?"}}}}});
}

TEST_CASE("images become JPEG data URL parts of the user message", "[model][request]") {
  const cv::Mat frame = test_pattern(640, 480);
  const json body = ChatRequest().user("Frames:").image(frame, ImageOptions{320, 80}).text("Answer in JSON.").body();
  const json& content = body["messages"][0]["content"];
  REQUIRE(content.is_array());
  REQUIRE(content.size() == 3);
  CHECK(content[0] == json{{"type", "text"}, {"text", "Frames:"}});
  CHECK(content[1]["type"] == "image_url");
  CHECK(content[2] == json{{"type", "text"}, {"text", "Answer in JSON."}});
  const cv::Mat decoded = decode_data_url(content[1]["image_url"]["url"]);
  CHECK(decoded.cols == 320);  // longest side scaled to max_side, aspect kept
  CHECK(decoded.rows == 240);
  // The decoded image resembles the source (JPEG is lossy; the pattern survives).
  cv::Mat expected;
  cv::resize(frame, expected, {320, 240}, 0, 0, cv::INTER_AREA);
  CHECK(cv::norm(decoded, expected, cv::NORM_L1) / (320.0 * 240 * 3) < 12.0);
}

TEST_CASE("small images are not upscaled and quality changes the size", "[model][request]") {
  const cv::Mat frame = test_pattern(200, 100);
  const auto low = aura::model::encode_jpeg(frame, ImageOptions{1024, 20});
  const auto high = aura::model::encode_jpeg(frame, ImageOptions{1024, 95});
  CHECK(low.size() < high.size());
  const cv::Mat decoded = cv::imdecode(high, cv::IMREAD_COLOR);
  CHECK(decoded.cols == 200);
  CHECK(decoded.rows == 100);
}

TEST_CASE("gray and BGRA images are accepted, others refused", "[model][request]") {
  const cv::Mat gray(60, 80, CV_8UC1, cv::Scalar(128));
  const cv::Mat bgra(60, 80, CV_8UC4, cv::Scalar(10, 20, 30, 255));
  CHECK(decode_data_url(aura::model::jpeg_data_url(gray, {})).cols == 80);
  CHECK(decode_data_url(aura::model::jpeg_data_url(bgra, {})).rows == 60);
  CHECK_THROWS_AS(aura::model::encode_jpeg(cv::Mat(), {}), ModelError);
  CHECK_THROWS_WITH(aura::model::encode_jpeg(cv::Mat(4, 4, CV_32FC1), {}), Catch::Contains("expected 8-bit gray, BGR or BGRA"));
  CHECK_THROWS_WITH(aura::model::encode_jpeg(gray, ImageOptions{64, 0}), Catch::Contains("jpeg_quality 0"));
}

TEST_CASE("structured output is the nested response_format.json_schema", "[model][request]") {
  const json schema = {{"type", "object"}, {"properties", {{"next_action", {{"type", "string"}}}}},
                       {"required", {"next_action"}}};
  const json body = ChatRequest().user("x").json_schema("intent_state", schema).temperature(0.2).max_tokens(256).body();
  CHECK(body["response_format"] ==
        json{{"type", "json_schema"}, {"json_schema", {{"name", "intent_state"}, {"schema", schema}, {"strict", true}}}});
  CHECK(body["temperature"] == 0.2);
  CHECK(body["max_tokens"] == 256);
}

TEST_CASE("the same image and options give the same data URL", "[model][request]") {
  const cv::Mat frame = test_pattern(320, 240);
  CHECK(aura::model::jpeg_data_url(frame, {256, 70}) == aura::model::jpeg_data_url(frame.clone(), {256, 70}));
}
