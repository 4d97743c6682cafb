#include "auraplug/pose/http_pose_client.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "aura/model/codec.hpp"
#include "aura/model/json_post.hpp"

namespace aura::pose {

struct HttpPoseClient::Impl {
  explicit Impl(HttpSettings s) : settings(std::move(s)) {}
  HttpSettings settings;
  model::JsonPoster poster;
};

HttpPoseClient::HttpPoseClient(HttpSettings settings) try : impl_(std::make_unique<Impl>(std::move(settings))) {
} catch (const model::JsonPostError& e) {
  throw PoseServiceError(e.what());
}

HttpPoseClient::~HttpPoseClient() = default;

const HttpSettings& HttpPoseClient::settings() const { return impl_->settings; }

PoseMessage HttpPoseClient::request(const ImageView& image, const std::vector<std::string>& want) {
  const HttpSettings& s = impl_->settings;
  const cv::Mat bgr(image.height, image.width, CV_8UC3, const_cast<std::uint8_t*>(image.data), image.stride);
  std::vector<std::uint8_t> jpeg;
  cv::imencode(".jpg", bgr, jpeg, {cv::IMWRITE_JPEG_QUALITY, s.jpeg_quality});
  const nlohmann::json request = {{"image", {{"format", "jpeg"}, {"data", model::base64_encode(jpeg)}}},
                                  {"width", image.width},
                                  {"height", image.height},
                                  {"want", want}};
  model::JsonPostReply reply;
  try {
    reply = impl_->poster.post(s.url, request.dump(), s.timeout_s);
  } catch (const model::JsonPostError& e) {
    throw PoseServiceError("pose service " + s.url + ": " + e.what());
  }
  if (reply.status != 200)
    throw PoseServiceError("pose service " + s.url + " answered HTTP " + std::to_string(reply.status) + ": " +
                           reply.body.substr(0, 200));
  try {
    return parse_pose_text(reply.body, "pose service " + s.url);
  } catch (const PoseMessageError& e) {
    throw PoseServiceError(e.what());
  }
}

}  // namespace aura::pose
