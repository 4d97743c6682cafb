// auraplug/perception/segmenter.hpp -- segmentation backends behind one interface.
//
// A Segmenter turns one BGR8 frame into labelled detections (mask, box, score, optional
// pose); it knows nothing of regions, objects or identity -- that is SceneTracker's job.
// make_segmenter() builds the backend the configuration names:
//   color  HSV thresholds per label (at most 8 labels), opening + closing, one detection
//          per connected component above min_area_px; score = the component's fill
//          ratio of its box. Pixels are classified through a 2^24-entry BGR lookup table
//          built once from cv::cvtColor(BGR2HSV) + the ranges, so a frame costs one pass
//          (identical results to converting and thresholding every frame).
//   aruco  ArUco markers (OpenCV contrib); the mask is the marker quad scaled about its
//          centre; with intrinsics and marker length also the 6-DOF pose; score 1.
//   http   the external segmentation service of auraplug/perception/wire.hpp, over libcurl.
// segment() throws SegmentationError when the backend cannot produce a result for this
// frame (service down, bad response); the caller decides to skip the frame.
// THREAD: one instance is used by one thread at a time.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "auraplug/perception/config.hpp"
#include "auraplug/perception/types.hpp"

namespace aura::perception {

class SegmentationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Segmenter {
 public:
  virtual ~Segmenter() = default;
  virtual std::vector<Detection> segment(const cv::Mat& bgr) = 0;
};

class ColorSegmenter final : public Segmenter {
 public:
  explicit ColorSegmenter(ColorSettings settings);
  std::vector<Detection> segment(const cv::Mat& bgr) override;

 private:
  static constexpr std::size_t kMaxLabels = 8;

  ColorSettings settings_;
  std::vector<std::uint8_t> lut_;  // BGR (b << 16 | g << 8 | r) -> bit per label, in settings_ order
  cv::Mat kernel_;
  cv::Mat classes_, mask_, labels_, stats_, centroids_;  // reused across frames
};

class ArucoSegmenter final : public Segmenter {
 public:
  explicit ArucoSegmenter(ArucoSettings settings);  // throws std::invalid_argument on an unknown dictionary
  ~ArucoSegmenter() override;
  std::vector<Detection> segment(const cv::Mat& bgr) override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

class HttpSegmenter final : public Segmenter {
 public:
  explicit HttpSegmenter(HttpSettings settings);
  ~HttpSegmenter() override;
  std::vector<Detection> segment(const cv::Mat& bgr) override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

std::unique_ptr<Segmenter> make_segmenter(const PerceptionConfig& config);

// OpenCV's predefined dictionary id for a name such as "DICT_4X4_50"; -1 when unknown.
int aruco_dictionary_id(const std::string& name);

}  // namespace aura::perception
