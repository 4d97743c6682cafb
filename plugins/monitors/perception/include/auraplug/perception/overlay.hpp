// auraplug/perception/overlay.hpp -- a picture of what the monitor decided, for people.
//
// render_overlay() draws the frame with each region's mask blended in a colour of its own
// (a held mask hatched darker), region ids at their centroids, each object's mask outline
// and box in red (grey when not visible this frame) and a label
// "<object> -> <region> [rule rho=0.83]". OverlayWriter writes every n-th rendered frame
// as <dir>/perception_<sequence, 8 digits>.png (creating dir) and returns the path, which
// the evidence offers to the dashboard as x-perception.overlay.
#pragma once

#include <optional>
#include <string>

#include <opencv2/core.hpp>

#include "auraplug/perception/config.hpp"
#include "auraplug/perception/tracker.hpp"

namespace aura::perception {

cv::Mat render_overlay(const cv::Mat& bgr, const SceneState& state);

class OverlayWriter {
 public:
  explicit OverlayWriter(OverlaySettings settings);  // throws std::runtime_error if dir cannot be created
  // Writes this frame when due; returns its path then. Throws std::runtime_error on a write failure.
  std::optional<std::string> maybe_write(const cv::Mat& bgr, const SceneState& state);

 private:
  OverlaySettings settings_;
  std::uint64_t frames_ = 0;
};

}  // namespace aura::perception
