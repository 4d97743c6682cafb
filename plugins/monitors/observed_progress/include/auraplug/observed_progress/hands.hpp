// auraplug/observed_progress/hands.hpp -- where the person's hands are in an overhead frame.
//
// The arms and hands are segmented by colour (HSV ranges in OpenCV's scale: H 0-180, S and
// V 0-255; the twin's rendered arms, or skin or sleeve colour on real video), on a frame
// shrunk by `downscale` (nearest neighbour) to keep the cost low. Each connected blob of at
// least `min_area_px` pixels (counted at full resolution) is an arm. The person stands at
// `body_edge` of the image: the blob's point nearest that edge is where the arm comes in,
// its point farthest from there is the fingertip, and the hand is `hand_offset_px` back
// from the fingertip toward the entry (the palm, not the fingertip, dwells over an object).
// Positions are in full-resolution pixels, largest blob first.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace aura::observed_progress {

struct HsvRange {
  cv::Scalar lo, hi;
};

enum class BodyEdge { bottom, top, left, right };

struct HandConfig {
  std::vector<HsvRange> ranges;
  int min_area_px = 60;
  BodyEdge body_edge = BodyEdge::bottom;
  double hand_offset_px = 12.0;
  int downscale = 2;
  int max_hands = 2;
};

struct Hand {
  cv::Point2d position;  // the palm, full-resolution pixels
  cv::Point2d tip;
  cv::Point2d entry;
  int area_px = 0;
};

// THREAD: a HandFinder is used from one thread at a time (it keeps scratch images).
class HandFinder {
 public:
  explicit HandFinder(HandConfig config) : config_(std::move(config)) {}
  // The hands in a BGR8 frame. Throws std::invalid_argument for an empty or non-BGR8 image.
  std::vector<Hand> find(const cv::Mat& bgr);
  const HandConfig& config() const { return config_; }

 private:
  HandConfig config_;
  cv::Mat small_, hsv_, mask_, part_, labels_, stats_, centroids_;
};

}  // namespace aura::observed_progress
