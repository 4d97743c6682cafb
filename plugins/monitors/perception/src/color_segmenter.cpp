#include <opencv2/imgproc.hpp>

#include "auraplug/perception/segmenter.hpp"

namespace aura::perception {

ColorSegmenter::ColorSegmenter(ColorSettings settings) : settings_(std::move(settings)) {
  if (settings_.labels.size() > kMaxLabels)
    throw std::invalid_argument("the color backend takes at most 8 labels, found " +
                                std::to_string(settings_.labels.size()));
  if (settings_.morph_kernel_px > 1)
    kernel_ = cv::getStructuringElement(cv::MORPH_RECT, {settings_.morph_kernel_px, settings_.morph_kernel_px});
  // Every 24-bit BGR colour once: row r holds b = r / 16, g = (r % 16) * 16 + c / 256, red = c % 256.
  cv::Mat all(4096, 4096, CV_8UC3);
  for (int row = 0; row < all.rows; ++row) {
    auto* p = all.ptr<cv::Vec3b>(row);
    for (int col = 0; col < all.cols; ++col) {
      const int index = row * 4096 + col;
      p[col] = cv::Vec3b(static_cast<std::uint8_t>(index >> 16), static_cast<std::uint8_t>((index >> 8) & 0xff),
                         static_cast<std::uint8_t>(index & 0xff));
    }
  }
  cv::Mat hsv, in_range, any;
  cv::cvtColor(all, hsv, cv::COLOR_BGR2HSV);
  lut_.assign(static_cast<std::size_t>(1) << 24, 0);
  int bit = 0;
  for (const auto& [label, spec] : settings_.labels) {
    any = cv::Mat::zeros(all.size(), CV_8UC1);
    for (const HsvRange& r : spec.ranges) {
      cv::inRange(hsv, cv::Scalar(r.lo[0], r.lo[1], r.lo[2]), cv::Scalar(r.hi[0], r.hi[1], r.hi[2]), in_range);
      any |= in_range;
    }
    cv::Mat lut(all.size(), CV_8UC1, lut_.data());  // a view: OR this label's bit in place
    cv::bitwise_or(lut, any & cv::Scalar(1 << bit), lut);
    ++bit;
  }
}

std::vector<Detection> ColorSegmenter::segment(const cv::Mat& bgr) {
  CV_Assert(bgr.type() == CV_8UC3);
  classes_.create(bgr.size(), CV_8UC1);
  const std::uint8_t* lut = lut_.data();
  for (int y = 0; y < bgr.rows; ++y) {
    const std::uint8_t* p = bgr.ptr<std::uint8_t>(y);
    std::uint8_t* out = classes_.ptr<std::uint8_t>(y);
    for (int x = 0; x < bgr.cols; ++x, p += 3)
      out[x] = lut[(static_cast<std::uint32_t>(p[0]) << 16) | (static_cast<std::uint32_t>(p[1]) << 8) | p[2]];
  }
  std::vector<Detection> out;
  const int margin = std::max(1, settings_.morph_kernel_px);
  int bit = 0;
  for (const auto& [label, spec] : settings_.labels) {
    cv::bitwise_and(classes_, cv::Scalar(1 << bit++), mask_);
    const cv::Rect content = cv::boundingRect(mask_);
    if (content.area() <= 0) continue;
    // Morphology and components only where the label occurs (plus the kernel's reach).
    const cv::Rect roi = cv::Rect(content.x - margin, content.y - margin, content.width + 2 * margin,
                                  content.height + 2 * margin) &
                         cv::Rect(0, 0, bgr.cols, bgr.rows);
    cv::Mat area = mask_(roi);
    if (!kernel_.empty()) {
      cv::morphologyEx(area, area, cv::MORPH_OPEN, kernel_);
      cv::morphologyEx(area, area, cv::MORPH_CLOSE, kernel_);
    }
    const int n = cv::connectedComponentsWithStats(area, labels_, stats_, centroids_, 8, CV_32S, cv::CCL_WU);
    for (int k = 1; k < n; ++k) {
      const int pixels = stats_.at<int>(k, cv::CC_STAT_AREA);
      if (pixels < spec.min_area_px) continue;
      const cv::Rect local(stats_.at<int>(k, cv::CC_STAT_LEFT), stats_.at<int>(k, cv::CC_STAT_TOP),
                           stats_.at<int>(k, cv::CC_STAT_WIDTH), stats_.at<int>(k, cv::CC_STAT_HEIGHT));
      Detection d;
      d.label = label;
      d.mask = Mask{local + roi.tl(), labels_(local) == k};
      d.area = pixels;
      d.centroid = {roi.x + centroids_.at<double>(k, 0), roi.y + centroids_.at<double>(k, 1)};
      d.score = static_cast<double>(pixels) / local.area();
      out.push_back(std::move(d));
    }
  }
  return out;
}

}  // namespace aura::perception
