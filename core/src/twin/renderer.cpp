#include "aura/twin/renderer.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "aura/twin/robot.hpp"

namespace aura::twin {

namespace {

const cv::Scalar kFloor(58, 58, 58);
const cv::Scalar kRobotLink(170, 170, 170);
const cv::Scalar kRobotJoint(110, 110, 110);
const cv::Scalar kRobotBase(90, 90, 90);
const cv::Scalar kPlannedPath(255, 255, 0);  // cyan, HSV (90, 255, 255): no task colour is near it

cv::Point px(const cv::Point2d& p) { return {static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y))}; }

}  // namespace

cv::Point2d to_pixel(const RenderConfig& c, const Vec2& m) {
  return {c.base_px[0] - m[1] * c.px_per_m, c.base_px[1] - m[0] * c.px_per_m};
}

cv::Scalar bgr_of(const Hsv& hsv) {
  cv::Mat in(1, 1, CV_8UC3, cv::Scalar(hsv[0], hsv[1], hsv[2])), out;
  cv::cvtColor(in, out, cv::COLOR_HSV2BGR);
  const auto v = out.at<cv::Vec3b>(0, 0);
  return {static_cast<double>(v[0]), static_cast<double>(v[1]), static_cast<double>(v[2])};
}

Renderer::Renderer(const Script& script, RenderConfig config) : script_(script), config_(config) {}

void Renderer::render(const SceneState& scene, cv::Mat& out) const {
  out.create(config_.height, config_.width, CV_8UC3);
  out.setTo(kFloor);
  const double s = config_.px_per_m;
  for (const auto& [id, r] : script_.regions) {
    // x grows up the image, y grows to the left: the rectangle's corners swap.
    const cv::Point2d a = to_pixel(config_, {r.center[0] + r.size[0] / 2, r.center[1] + r.size[1] / 2});
    const cv::Point2d b = to_pixel(config_, {r.center[0] - r.size[0] / 2, r.center[1] - r.size[1] / 2});
    cv::rectangle(out, px(a), px(b), bgr_of(r.color), cv::FILLED, cv::LINE_8);
  }
  const auto draw_object = [&](const ObjectState& o) {
    const ObjectLook& look = script_.objects.at(o.id);
    const cv::Point2d c = to_pixel(config_, o.position);
    const cv::Scalar colour = bgr_of(look.color);
    if (look.shape == Shape::circle) {
      cv::circle(out, px(c), std::max(1, static_cast<int>(std::lround(look.size[0] * s / 2))), colour, cv::FILLED, cv::LINE_8);
    } else {
      const cv::Point2d half(look.size[1] * s / 2, look.size[0] * s / 2);
      cv::rectangle(out, px(c - half), px(c + half), colour, cv::FILLED, cv::LINE_8);
    }
  };
  // Larger objects first, so a cup on the scale stays visible.
  std::vector<const ObjectState*> resting;
  for (const auto& o : scene.objects)
    if (o.location != "robot" && o.location != "human") resting.push_back(&o);
  const auto area = [&](const ObjectState* o) {
    const auto& size = script_.objects.at(o->id).size;
    return size[0] * size[1];
  };
  std::stable_sort(resting.begin(), resting.end(), [&](auto* a, auto* b) { return area(a) > area(b); });
  for (const auto* o : resting) draw_object(*o);
  for (const auto& o : scene.objects)
    if (o.location == "human") draw_object(o);

  const cv::Scalar skin = bgr_of(script_.human.color);
  const int arm = std::max(2, static_cast<int>(std::lround(script_.human.arm_width_m * s)));
  for (std::size_t i = 0; i < 2; ++i) {
    const cv::Point shoulder = px(to_pixel(config_, script_.human.shoulders[i]));
    const cv::Point hand = px(to_pixel(config_, scene.hands[i]));
    cv::line(out, shoulder, hand, skin, arm, cv::LINE_8);
    cv::circle(out, hand, arm * 3 / 4, skin, cv::FILLED, cv::LINE_8);
  }

  const auto points = arm_points(scene.joints);
  const int link = std::max(2, static_cast<int>(std::lround(0.06 * s)));
  const cv::Point base = px(to_pixel(config_, {0.0, 0.0}));
  cv::circle(out, base, std::max(3, static_cast<int>(std::lround(0.08 * s))), kRobotBase, cv::FILLED, cv::LINE_8);
  for (std::size_t i = 1; i < points.size(); ++i) {
    const cv::Point a = px(to_pixel(config_, {points[i - 1].x(), points[i - 1].y()}));
    const cv::Point b = px(to_pixel(config_, {points[i].x(), points[i].y()}));
    cv::line(out, a, b, kRobotLink, link, cv::LINE_8);
    cv::circle(out, b, link / 2 + 1, kRobotJoint, cv::FILLED, cv::LINE_8);
  }
  for (const auto& o : scene.objects)
    if (o.location == "robot") draw_object(o);
  const cv::Point flange = px(to_pixel(config_, {points.back().x(), points.back().y()}));
  const int jaw = std::max(2, static_cast<int>(std::lround((0.05 - 0.03 * scene.gripper) * s)));
  cv::line(out, flange - cv::Point(jaw, 0), flange + cv::Point(jaw, 0), cv::Scalar(40, 40, 40), std::max(1, link / 3), cv::LINE_8);
  if (scene.planned_path.size() >= 2) {
    std::vector<cv::Point> path;
    for (const auto& p : scene.planned_path) path.push_back(px(to_pixel(config_, {p.x(), p.y()})));
    cv::polylines(out, path, false, kPlannedPath, std::max(1, static_cast<int>(std::lround(0.008 * s))), cv::LINE_8);
  }
}

}  // namespace aura::twin
