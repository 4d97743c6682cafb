#include <opencv2/imgproc.hpp>

#include "aura/perception/segmenter.hpp"

namespace aura::perception {

ColorSegmenter::ColorSegmenter(ColorSettings settings) : settings_(std::move(settings)) {
  if (settings_.morph_kernel_px > 1)
    kernel_ = cv::getStructuringElement(cv::MORPH_RECT, {settings_.morph_kernel_px, settings_.morph_kernel_px});
}

std::vector<Detection> ColorSegmenter::segment(const cv::Mat& bgr) {
  CV_Assert(bgr.type() == CV_8UC3);
  cv::cvtColor(bgr, hsv_, cv::COLOR_BGR2HSV);
  std::vector<Detection> out;
  for (const auto& [label, spec] : settings_.labels) {
    for (std::size_t i = 0; i < spec.ranges.size(); ++i) {
      const HsvRange& r = spec.ranges[i];
      cv::inRange(hsv_, cv::Scalar(r.lo[0], r.lo[1], r.lo[2]), cv::Scalar(r.hi[0], r.hi[1], r.hi[2]),
                  i == 0 ? mask_ : scratch_);
      if (i > 0) cv::bitwise_or(mask_, scratch_, mask_);
    }
    if (!kernel_.empty()) {
      cv::morphologyEx(mask_, mask_, cv::MORPH_OPEN, kernel_);
      cv::morphologyEx(mask_, mask_, cv::MORPH_CLOSE, kernel_);
    }
    const int n = cv::connectedComponentsWithStats(mask_, labels_, stats_, centroids_, 8, CV_32S);
    for (int k = 1; k < n; ++k) {
      const int area = stats_.at<int>(k, cv::CC_STAT_AREA);
      if (area < spec.min_area_px) continue;
      const cv::Rect box(stats_.at<int>(k, cv::CC_STAT_LEFT), stats_.at<int>(k, cv::CC_STAT_TOP),
                         stats_.at<int>(k, cv::CC_STAT_WIDTH), stats_.at<int>(k, cv::CC_STAT_HEIGHT));
      Detection d;
      d.label = label;
      d.mask = Mask{box, labels_(box) == k};
      d.area = area;
      d.centroid = {centroids_.at<double>(k, 0), centroids_.at<double>(k, 1)};
      d.score = static_cast<double>(area) / box.area();
      out.push_back(std::move(d));
    }
  }
  return out;
}

}  // namespace aura::perception
