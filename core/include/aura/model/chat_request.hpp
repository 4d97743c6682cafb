// aura/model/chat_request.hpp -- building an OpenAI-compatible chat request body.
//
//   ChatRequest request;
//   request.system("You track an SOP ...")
//          .user("Frames of the last 4 s:")
//          .image(frame, ImageOptions{.max_side = 768, .jpeg_quality = 80})
//          .json_schema("intent_state", schema);
//   nlohmann::json body = request.body();   // no "model": ModelService fills it
//
// Messages are {"role": ..., "content": "text"} when a message is plain text and
// {"role": ..., "content": [{"type": "text", ...}, {"type": "image_url", "image_url":
// {"url": "data:image/jpeg;base64,..."}}]} once it has an image. Structured output is
// the nested form {"type": "json_schema", "json_schema": {"name", "schema", "strict"}}.
// Audio is a part {"type": "input_audio", "input_audio": {"data": "<base64>", "format":
// "wav"}} (the shape OpenAI-compatible audio models take); stream() asks for a streamed
// answer ("stream": true, and "stream_options": {"include_usage": true} when asked).
// Value type; not shared between threads while being built.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core/mat.hpp>

namespace aura::model {

struct ImageOptions {
  int max_side = 1024;     // downscale (area interpolation, aspect kept) so max(w, h) <= this
  int jpeg_quality = 85;   // 1..100
};

// Encodes an 8-bit image (1 channel gray, 3 channels BGR, 4 channels BGRA) as JPEG bytes.
// Throws ModelError(invalid_request) for an empty or unsupported image.
std::vector<unsigned char> encode_jpeg(const cv::Mat& image, const ImageOptions& options);

// "data:image/jpeg;base64,<...>" of encode_jpeg(image, options).
std::string jpeg_data_url(const cv::Mat& image, const ImageOptions& options);

// "data:image/jpeg;base64,<...>" of JPEG bytes encoded elsewhere (not re-encoded).
std::string jpeg_data_url(const std::vector<unsigned char>& jpeg_bytes);

class ChatRequest {
 public:
  // Appends a message with the given role ("system", "user", "assistant").
  ChatRequest& message(std::string role, std::string text);
  ChatRequest& system(std::string text) { return message("system", std::move(text)); }
  ChatRequest& user(std::string text) { return message("user", std::move(text)); }

  // Adds a text part / an image part to the last message (a user message is started when
  // there is none or the last one is not from the user).
  ChatRequest& text(std::string text);
  ChatRequest& image(const cv::Mat& image, const ImageOptions& options);
  ChatRequest& image_url(std::string url);  // an already built data URL (or http URL)
  // An audio part with the file's bytes (base64 encoded here); format "wav" or "mp3".
  ChatRequest& audio(const std::vector<std::uint8_t>& bytes, std::string format = "wav");

  ChatRequest& stream(bool include_usage = true);

  // Structured output: response_format = {"type": "json_schema", "json_schema":
  // {"name": name, "schema": schema, "strict": strict}}.
  ChatRequest& json_schema(std::string name, nlohmann::json schema, bool strict = true);

  ChatRequest& temperature(double value);
  ChatRequest& max_tokens(int value);

  // The request body: messages, and response_format / temperature / max_tokens when set.
  nlohmann::json body() const;

 private:
  nlohmann::json& user_parts();
  nlohmann::json messages_ = nlohmann::json::array();
  std::optional<nlohmann::json> response_format_;
  std::optional<double> temperature_;
  std::optional<int> max_tokens_;
  std::optional<bool> stream_include_usage_;  // set: "stream": true
};

}  // namespace aura::model
