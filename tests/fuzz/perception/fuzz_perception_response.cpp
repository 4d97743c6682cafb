// Fuzzes the segmentation service's response decoder (JSON, base64, PNG, COCO RLE): any
// input must either decode into detections inside the frame or throw ResponseError.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "auraplug/perception/wire.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    for (const auto& d : aura::perception::decode_response(text, {64, 48}, 0.0)) {
      if ((d.mask.box & cv::Rect(0, 0, 64, 48)) != d.mask.box || d.area <= 0) __builtin_trap();
    }
  } catch (const aura::perception::ResponseError&) {
  }
  try {
    aura::perception::rle_counts_from_string(text);
  } catch (const aura::perception::ResponseError&) {
  }
  return 0;
}
