#include "aura/model/chat_request.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "aura/model/codec.hpp"
#include "aura/model/errors.hpp"

namespace aura::model {

std::vector<unsigned char> encode_jpeg(const cv::Mat& image, const ImageOptions& options) {
  if (image.empty()) throw ModelError(ErrorKind::invalid_request, "cannot encode an empty image as JPEG");
  if (image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3 && image.channels() != 4)) {
    throw ModelError(ErrorKind::invalid_request,
                     "cannot encode image of type " + cv::typeToString(image.type()) +
                         " as JPEG, expected 8-bit gray, BGR or BGRA");
  }
  if (options.max_side < 1 || options.jpeg_quality < 1 || options.jpeg_quality > 100) {
    throw ModelError(ErrorKind::invalid_request,
                     "image options out of range: max_side " + std::to_string(options.max_side) +
                         " (expected >= 1), jpeg_quality " + std::to_string(options.jpeg_quality) +
                         " (expected 1..100)");
  }
  cv::Mat source = image;
  if (image.channels() == 4) cv::cvtColor(image, source, cv::COLOR_BGRA2BGR);
  const int longest = std::max(source.cols, source.rows);
  if (longest > options.max_side) {
    const double scale = static_cast<double>(options.max_side) / longest;
    const int width = std::max(1, static_cast<int>(std::lround(source.cols * scale)));
    const int height = std::max(1, static_cast<int>(std::lround(source.rows * scale)));
    cv::Mat resized;
    cv::resize(source, resized, cv::Size(width, height), 0, 0, cv::INTER_AREA);
    source = resized;
  }
  std::vector<unsigned char> bytes;
  const std::vector<int> parameters = {cv::IMWRITE_JPEG_QUALITY, options.jpeg_quality};
  if (!cv::imencode(".jpg", source, bytes, parameters) || bytes.empty()) {
    throw ModelError(ErrorKind::invalid_request, "OpenCV failed to encode the image as JPEG");
  }
  return bytes;
}

std::string jpeg_data_url(const std::vector<unsigned char>& jpeg_bytes) {
  return "data:image/jpeg;base64," + base64_encode(std::span<const std::uint8_t>(jpeg_bytes.data(), jpeg_bytes.size()));
}

std::string jpeg_data_url(const cv::Mat& image, const ImageOptions& options) {
  return jpeg_data_url(encode_jpeg(image, options));
}

ChatRequest& ChatRequest::message(std::string role, std::string text) {
  messages_.push_back({{"role", std::move(role)}, {"content", std::move(text)}});
  return *this;
}

nlohmann::json& ChatRequest::user_parts() {
  if (messages_.empty() || messages_.back()["role"] != "user") {
    messages_.push_back({{"role", "user"}, {"content", nlohmann::json::array()}});
  }
  nlohmann::json& content = messages_.back()["content"];
  if (content.is_string()) {
    std::string text = content.get<std::string>();
    content = nlohmann::json::array();
    if (!text.empty()) content.push_back({{"type", "text"}, {"text", std::move(text)}});
  }
  return content;
}

ChatRequest& ChatRequest::text(std::string text) {
  user_parts().push_back({{"type", "text"}, {"text", std::move(text)}});
  return *this;
}

ChatRequest& ChatRequest::image(const cv::Mat& image, const ImageOptions& options) {
  return image_url(jpeg_data_url(image, options));
}

ChatRequest& ChatRequest::image_url(std::string url) {
  user_parts().push_back({{"type", "image_url"}, {"image_url", {{"url", std::move(url)}}}});
  return *this;
}

ChatRequest& ChatRequest::audio(const std::vector<std::uint8_t>& bytes, std::string format) {
  user_parts().push_back({{"type", "input_audio"},
                          {"input_audio", {{"data", base64_encode(std::span<const std::uint8_t>(bytes.data(), bytes.size()))},
                                           {"format", std::move(format)}}}});
  return *this;
}

ChatRequest& ChatRequest::stream(bool include_usage) {
  stream_include_usage_ = include_usage;
  return *this;
}

ChatRequest& ChatRequest::json_schema(std::string name, nlohmann::json schema, bool strict) {
  response_format_ = nlohmann::json{
      {"type", "json_schema"},
      {"json_schema", {{"name", std::move(name)}, {"schema", std::move(schema)}, {"strict", strict}}}};
  return *this;
}

ChatRequest& ChatRequest::temperature(double value) {
  temperature_ = value;
  return *this;
}

ChatRequest& ChatRequest::max_tokens(int value) {
  max_tokens_ = value;
  return *this;
}

nlohmann::json ChatRequest::body() const {
  nlohmann::json out = {{"messages", messages_}};
  if (response_format_) out["response_format"] = *response_format_;
  if (temperature_) out["temperature"] = *temperature_;
  if (max_tokens_) out["max_tokens"] = *max_tokens_;
  if (stream_include_usage_) {
    out["stream"] = true;
    if (*stream_include_usage_) out["stream_options"] = {{"include_usage", true}};
  }
  return out;
}

}  // namespace aura::model
