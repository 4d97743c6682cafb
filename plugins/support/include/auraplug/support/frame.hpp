// auraplug/support/frame.hpp -- a host frame as the 3-channel BGR8 image OpenCV code
// expects.
#pragma once

#include <string_view>

#include <aura/plugin.hpp>
#include <opencv2/core.hpp>

namespace aura::support {

// BGR8 frames are viewed without a copy (the view lives as long as the frame); RGB8, BGRA8
// and GRAY8 are converted into a new CV_8UC3 image. Any other pixel format throws
// sdk::Error(AURA_INVALID_ARGUMENT, "<who>: unsupported pixel format N").
cv::Mat bgr_of(const sdk::Frame& frame, std::string_view who);

}  // namespace aura::support
