#include "auraplug/perception/types.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace aura::perception {

double Mask::area() const { return empty() ? 0.0 : static_cast<double>(cv::countNonZero(bits)); }

bool Mask::contains(cv::Point p) const {
  if (empty() || !box.contains(p)) return false;
  return bits.at<std::uint8_t>(p.y - box.y, p.x - box.x) != 0;
}

Mask crop_to_content(const cv::Mat& full_frame_mask) {
  CV_Assert(full_frame_mask.type() == CV_8UC1);
  const cv::Rect box = cv::boundingRect(full_frame_mask);
  if (box.area() <= 0) return {};
  return Mask{box, full_frame_mask(box) != 0};
}

double intersection_area(const Mask& a, const Mask& b) {
  if (a.empty() || b.empty()) return 0.0;
  const cv::Rect common = a.box & b.box;
  if (common.area() <= 0) return 0.0;
  cv::Mat both;
  cv::bitwise_and(a.bits(common - a.box.tl()), b.bits(common - b.box.tl()), both);
  return static_cast<double>(cv::countNonZero(both));
}

bool finish_detection(Detection& detection) {
  if (detection.mask.empty()) return false;
  const cv::Moments m = cv::moments(detection.mask.bits, true);
  if (m.m00 <= 0) return false;
  detection.area = m.m00;
  detection.centroid = {detection.mask.box.x + m.m10 / m.m00, detection.mask.box.y + m.m01 / m.m00};
  return true;
}

}  // namespace aura::perception
