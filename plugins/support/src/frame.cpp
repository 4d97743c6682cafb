#include "auraplug/support/frame.hpp"

#include <string>

#include <opencv2/imgproc.hpp>

namespace aura::support {

cv::Mat bgr_of(const sdk::Frame& frame, std::string_view who) {
  auto* data = const_cast<std::uint8_t*>(frame.data);  // cv::Mat has no const view; nothing writes to it
  const int w = static_cast<int>(frame.width), h = static_cast<int>(frame.height);
  const auto converted = [&](int type, int code) {
    cv::Mat out;
    cv::cvtColor(cv::Mat(h, w, type, data, frame.stride), out, code);
    return out;
  };
  switch (frame.pixel_format) {
    case AURA_PIXEL_BGR8: return cv::Mat(h, w, CV_8UC3, data, frame.stride);
    case AURA_PIXEL_RGB8: return converted(CV_8UC3, cv::COLOR_RGB2BGR);
    case AURA_PIXEL_BGRA8: return converted(CV_8UC4, cv::COLOR_BGRA2BGR);
    case AURA_PIXEL_GRAY8: return converted(CV_8UC1, cv::COLOR_GRAY2BGR);
    default:
      throw sdk::Error(AURA_INVALID_ARGUMENT,
                       std::string(who) + ": unsupported pixel format " + std::to_string(frame.pixel_format));
  }
}

}  // namespace aura::support
