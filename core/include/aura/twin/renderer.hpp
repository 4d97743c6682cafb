// aura/twin/renderer.hpp -- the top-down workspace image of a twin scene (OpenCV).
//
// Drawn as the overhead camera sees it, in painter's order: the floor, each region (a filled
// table in its script colour), each object (circle or box in its own colour; an object in
// the gripper or a hand is drawn on top), the human's arms (from the shoulders at the image
// edge to the hands, skin colour), then the robot: its base and the links between the joint
// origins of forward kinematics projected onto the table plane, and the gripper; last, while
// the robot's run follows a planned path, that path's fingertip polyline (cyan, BGR
// 255,255,0; SceneState::planned_path) projected the same way. Metres map
// to pixels by RenderConfig (image right = -y, image down = -x of the robot base frame).
// Pure: the same scene and config give the same pixels.
#pragma once

#include <opencv2/core.hpp>

#include "aura/twin/script.hpp"
#include "aura/twin/twin.hpp"

namespace aura::twin {

cv::Point2d to_pixel(const RenderConfig& config, const Vec2& metres);
// BGR of an OpenCV HSV triple.
cv::Scalar bgr_of(const Hsv& hsv);

class Renderer {
 public:
  Renderer(const Script& script, RenderConfig config);
  // Draws `scene` into `out` (reallocated to height x width, CV_8UC3).
  void render(const SceneState& scene, cv::Mat& out) const;

 private:
  const Script& script_;
  RenderConfig config_;
};

}  // namespace aura::twin
