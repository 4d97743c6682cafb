// auraplug/perception/wire.hpp -- the segmentation service's wire format and its codecs.
//
// docs/perception.md is the normative description. In short: the monitor POSTs
//   {"image": {"mime": "image/jpeg", "width": W, "height": H, "data": "<base64>"},
//    "prompts": ["table", "bottle"], "min_score": 0.0}
// and the service answers 200 with
//   {"detections": [{"label": "bottle", "score": 0.93, "box": [x, y, w, h],
//                    "mask": {"format": "rle", "size": [H, W], "counts": "<COCO string>" | [n, ...]}
//                          | {"format": "png", "data": "<base64 PNG, W×H or box-sized>"}}]}
// RLE follows COCO: column-major runs over an H×W image, starting with a run of zeros;
// counts is either the plain integer array or COCO's compact string. Every decoder here
// rejects malformed input with ResponseError naming the JSON pointer; none trusts a size.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <opencv2/core.hpp>

#include "auraplug/perception/types.hpp"

namespace aura::perception {

class ResponseError : public std::runtime_error {
 public:
  ResponseError(const std::string& pointer, const std::string& message)
      : std::runtime_error(pointer.empty() ? message : pointer + ": " + message), pointer_(pointer) {}
  const std::string& pointer() const { return pointer_; }

 private:
  std::string pointer_;
};

// Standard padded base64 (aura/model/codec.hpp) for the wire's byte strings. Decoding throws
// ResponseError (pointer "") on anything else.
std::string base64_encode(std::string_view bytes);
std::string base64_decode(std::string_view text);

// Run-length encoding of a binary mask in COCO's convention.
struct Rle {
  int height = 0;
  int width = 0;
  std::vector<std::uint32_t> counts;  // alternating runs, zeros first, column-major
};

Rle rle_encode(const cv::Mat& mask);            // CV_8UC1, non-zero = set
cv::Mat rle_decode(const Rle& rle);             // CV_8UC1 0/255; throws if runs do not sum to H*W
std::string rle_counts_to_string(const std::vector<std::uint32_t>& counts);
std::vector<std::uint32_t> rle_counts_from_string(std::string_view text);  // throws ResponseError

// The request body for one frame (BGR8), JPEG-encoded at `jpeg_quality`.
std::string encode_request(const cv::Mat& bgr, const std::vector<std::string>& prompts, int jpeg_quality,
                           double min_score);

// Parses a response body into detections in frame coordinates (masks clipped to the frame,
// cropped to their content). Detections below min_score or with an empty mask are dropped.
std::vector<Detection> decode_response(std::string_view body, cv::Size frame_size, double min_score);

}  // namespace aura::perception
