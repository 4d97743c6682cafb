#include "aura/model/json_post.hpp"
#include "auraplug/perception/segmenter.hpp"
#include "auraplug/perception/wire.hpp"

namespace aura::perception {

struct HttpSegmenter::Impl {
  explicit Impl(HttpSettings s) : settings(std::move(s)) {}
  HttpSettings settings;
  model::JsonPoster poster;
};

HttpSegmenter::HttpSegmenter(HttpSettings settings) try : impl_(std::make_unique<Impl>(std::move(settings))) {
} catch (const model::JsonPostError& e) {
  throw SegmentationError(e.what());
}

HttpSegmenter::~HttpSegmenter() = default;

std::vector<Detection> HttpSegmenter::segment(const cv::Mat& bgr) {
  const HttpSettings& s = impl_->settings;
  const std::string body = encode_request(bgr, s.prompts, s.jpeg_quality, s.min_score);
  model::JsonPostReply reply;
  try {
    reply = impl_->poster.post(s.url, body, s.timeout_s);
  } catch (const model::JsonPostError& e) {
    throw SegmentationError("segmentation service " + s.url + ": " + e.what());
  }
  if (reply.status != 200)
    throw SegmentationError("segmentation service " + s.url + " answered HTTP " + std::to_string(reply.status) + ": " +
                            reply.body.substr(0, 200));
  try {
    return decode_response(reply.body, bgr.size(), s.min_score);
  } catch (const ResponseError& e) {
    throw SegmentationError("segmentation service " + s.url + " sent a bad response: " + e.what());
  }
}

}  // namespace aura::perception
