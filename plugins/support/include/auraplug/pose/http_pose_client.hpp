// auraplug/pose/http_pose_client.hpp -- a pose service over local HTTP/JSON.
//
// Each request POSTs the frame as JPEG to `url`:
//   {"image": {"format": "jpeg", "data": "<base64>"}, "width": W, "height": H,
//    "want": ["hands"] | ["bodies"] | ["hands", "bodies"]}
// and the service answers 200 with a pose message (auraplug/pose/pose_message.hpp). Any
// transport error, non-200 status or bad answer throws PoseServiceError naming the URL.
#pragma once

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "auraplug/pose/pose_message.hpp"

namespace aura::pose {

class PoseServiceError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct HttpSettings {
  std::string url;
  double timeout_s = 2.0;
  int jpeg_quality = 80;
};

// A borrowed BGR8 image (the host's frame), valid during the call.
struct ImageView {
  const std::uint8_t* data = nullptr;
  int width = 0, height = 0;
  std::size_t stride = 0;
};

class HttpPoseClient {
 public:
  explicit HttpPoseClient(HttpSettings settings);
  ~HttpPoseClient();
  HttpPoseClient(const HttpPoseClient&) = delete;
  HttpPoseClient& operator=(const HttpPoseClient&) = delete;

  PoseMessage request(const ImageView& image, const std::vector<std::string>& want);
  const HttpSettings& settings() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace aura::pose
