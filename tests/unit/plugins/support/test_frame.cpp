// support::bgr_of: every pixel format the ABI defines becomes a 3-channel BGR8 image with
// the frame's pixels, a BGR8 frame without a copy.
#include <catch2/catch.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "auraplug/support/frame.hpp"

namespace {

using aura::sdk::Frame;
using aura::support::bgr_of;

// A 2x2 frame of `format` whose rows start `stride` bytes apart.
Frame frame(const std::vector<std::uint8_t>& bytes, aura_pixel_format format, std::uint32_t stride) {
  return Frame{2, 2, stride, format, 0, 0, "workspace", bytes.data()};
}

cv::Vec3b at(const cv::Mat& image, int row, int col) { return image.at<cv::Vec3b>(row, col); }

}  // namespace

TEST_CASE("a BGR8 frame is viewed in place, stride and all", "[plugins][support][frame]") {
  // rows of 2 pixels, 6 bytes, padded to 8
  const std::vector<std::uint8_t> bytes = {1, 2, 3, 4, 5, 6, 0, 0, 7, 8, 9, 10, 11, 12, 0, 0};
  const cv::Mat image = bgr_of(frame(bytes, AURA_PIXEL_BGR8, 8), "test");
  CHECK(image.type() == CV_8UC3);
  CHECK(image.data == bytes.data());
  CHECK(at(image, 1, 1) == cv::Vec3b(10, 11, 12));
}

TEST_CASE("an RGB8 frame is converted to BGR", "[plugins][support][frame]") {
  const std::vector<std::uint8_t> bytes = {10, 20, 30, 40, 50, 60, 0, 0, 70, 80, 90, 100, 110, 120, 0, 0};
  const cv::Mat image = bgr_of(frame(bytes, AURA_PIXEL_RGB8, 8), "test");
  CHECK(image.type() == CV_8UC3);
  CHECK(image.data != bytes.data());
  CHECK(at(image, 0, 0) == cv::Vec3b(30, 20, 10));
  CHECK(at(image, 1, 1) == cv::Vec3b(120, 110, 100));
}

TEST_CASE("a BGRA8 frame loses its alpha, not its colour", "[plugins][support][frame]") {
  const std::vector<std::uint8_t> bytes = {1, 2, 3, 255, 4, 5, 6, 0, 7, 8, 9, 128, 10, 11, 12, 64};
  const cv::Mat image = bgr_of(frame(bytes, AURA_PIXEL_BGRA8, 8), "test");
  CHECK(image.type() == CV_8UC3);
  CHECK(at(image, 0, 1) == cv::Vec3b(4, 5, 6));
  CHECK(at(image, 1, 0) == cv::Vec3b(7, 8, 9));
}

TEST_CASE("a GRAY8 frame becomes three equal channels", "[plugins][support][frame]") {
  const std::vector<std::uint8_t> bytes = {10, 20, 0, 0, 30, 40, 0, 0};
  const cv::Mat image = bgr_of(frame(bytes, AURA_PIXEL_GRAY8, 4), "test");
  CHECK(image.type() == CV_8UC3);
  CHECK(at(image, 0, 1) == cv::Vec3b(20, 20, 20));
  CHECK(at(image, 1, 0) == cv::Vec3b(30, 30, 30));
}

TEST_CASE("an unknown pixel format is an invalid argument naming the plugin", "[plugins][support][frame]") {
  const std::vector<std::uint8_t> bytes(16, 0);
  try {
    (void)bgr_of(frame(bytes, 99, 8), "perception");
    FAIL("no error");
  } catch (const aura::sdk::Error& e) {
    CHECK(e.status() == AURA_INVALID_ARGUMENT);
    CHECK(std::string(e.what()) == "perception: unsupported pixel format 99");
  }
}
