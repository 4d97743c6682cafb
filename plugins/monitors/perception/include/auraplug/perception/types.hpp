// auraplug/perception/types.hpp -- what a segmentation backend hands to the spatial reasoning.
//
// A Detection is one instance found in one frame: the backend's label (a colour label, an
// ArUco marker's label, or a text prompt of the segmentation service), a box in frame
// pixels, a binary mask cropped to that box, a score in [0, 1] and, when the backend can
// tell, a 6-DOF pose in the camera frame. Masks are cropped so that overlap ratios cost
// only the intersection of two boxes. Value types only; no backend state leaks through.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace aura::perception {

// A binary mask covering `box` of the frame: `bits` is CV_8UC1 of box.size(), 0 or 255.
struct Mask {
  cv::Rect box;
  cv::Mat bits;

  bool empty() const { return box.area() <= 0 || bits.empty(); }
  // Pixels set; computed by the caller that built the mask (cv::countNonZero otherwise).
  double area() const;
  // Whether frame pixel p is inside the mask.
  bool contains(cv::Point p) const;
};

// Makes a Mask from a full-frame binary image (any non-zero pixel is set), cropped to the
// bounding box of its set pixels; empty when no pixel is set.
Mask crop_to_content(const cv::Mat& full_frame_mask);

// Number of pixels set in both masks (|A ∩ B|).
double intersection_area(const Mask& a, const Mask& b);

// Camera-frame pose: position in metres, orientation a unit quaternion (w, x, y, z).
struct Pose {
  std::array<double, 3> position{};
  std::array<double, 4> orientation{1.0, 0.0, 0.0, 0.0};
};

struct Detection {
  std::string label;
  Mask mask;
  double area = 0.0;          // pixels set in mask
  cv::Point2d centroid;       // of the mask, frame pixels
  double score = 1.0;         // in [0, 1]
  std::optional<Pose> pose;   // ArUco with intrinsics only
};

// Fills area and centroid from the mask (moments); returns false for an empty mask.
bool finish_detection(Detection& detection);

}  // namespace aura::perception
