// The planned path in the twin (issue #20): the twin's robot takes the OMPL path round the
// task's collision scene for a plan=true move, as the executor's arm does, and keeps its
// fingertip polyline while the run lasts; the renderer draws it in cyan over the overhead
// view, and draws nothing of that colour without a plan.
#include <catch2/catch.hpp>

#include <opencv2/imgproc.hpp>

#include "aura/action/arm_model.hpp"
#include "aura/action/kinematics.hpp"
#include "aura/action/named_positions.hpp"
#include "aura/twin/renderer.hpp"
#include "aura/twin/robot.hpp"
#include "twin_fixture.hpp"

namespace {

const std::string kShelf = std::string(AURA_SOURCE_DIR) + "/tests/fixtures/tasks/shelf_planned";

// Cyan (the path's colour, HSV 90 +- 5, saturated and bright) pixels of the frame.
cv::Mat cyan_mask(const cv::Mat& bgr) {
  cv::Mat hsv, mask;
  cv::cvtColor(bgr, hsv, cv::COLOR_BGR2HSV);
  cv::inRange(hsv, cv::Scalar(85, 200, 200), cv::Scalar(95, 255, 255), mask);
  return mask;
}

Eigen::Vector3d fingertip(const aura::action::Joints& q) {
  return aura::action::ur5::forward(q) * Eigen::Vector3d(0.0, 0.0, aura::action::ToolVolume{}.length);
}

}  // namespace

TEST_CASE("the twin's robot plans the plan=true move round the shelf and keeps its path while the run lasts") {
  const aura::task::Task task = aura::task::load_task(kShelf);
  const auto named = aura::action::NamedPositions::load(kShelf + "/named_positions.json");
  aura::twin::TwinRobot robot(task);
  robot.start("sweep_planned", nlohmann::json::object(), 0.0);
  double t = 0.0;
  while (robot.busy() && robot.planned_path().empty() && t < 60.0) robot.advance_to(t += 0.1);
  REQUIRE(robot.busy());
  const std::vector<Eigen::Vector3d> path = robot.planned_path();
  REQUIRE(path.size() > 16);  // at least two pieces: it went round
  CHECK((path.front() - fingertip(*named.find("left_of_shelf")->joints)).norm() < 1e-6);
  CHECK((path.back() - fingertip(*named.find("right_of_shelf")->joints)).norm() < 1e-6);
  while (robot.busy() && t < 120.0) robot.advance_to(t += 0.1);
  auto finished = robot.take_finished();
  REQUIRE(finished);
  CHECK(finished->second);  // succeeded
  CHECK(robot.planned_path().empty());  // drawn only while the skill runs
  CHECK((robot.state().joints - *named.find("right_of_shelf")->joints).cwiseAbs().maxCoeff() < 1e-6);
}

TEST_CASE("the rendered frame shows the planned path in cyan along its projection, and none without a plan") {
  aura::twin::Twin twin(aura::test::hand_layup(), aura::test::hand_layup_script(), {});
  twin.advance();
  aura::twin::Renderer renderer(twin.script(), twin.render_config());
  cv::Mat without, with;
  renderer.render(twin.scene(), without);
  CHECK(cv::countNonZero(cyan_mask(without)) == 0);

  // The shelf task's planned path, drawn over hand_layup's overhead view.
  const aura::task::Task task = aura::task::load_task(kShelf);
  aura::twin::TwinRobot robot(task);
  robot.start("sweep_planned", nlohmann::json::object(), 0.0);
  for (double t = 0.0; robot.busy() && robot.planned_path().empty() && t < 60.0;) robot.advance_to(t += 0.1);
  auto scene = twin.scene();
  scene.planned_path = robot.planned_path();
  REQUIRE(scene.planned_path.size() > 16);
  renderer.render(scene, with);
  const cv::Mat mask = cyan_mask(with);
  CHECK(cv::countNonZero(mask) > 50);
  int on_path = 0, inside = 0;
  for (const auto& p : scene.planned_path) {
    const cv::Point2d px = aura::twin::to_pixel(twin.render_config(), {p.x(), p.y()});
    const int x = static_cast<int>(std::lround(px.x)), y = static_cast<int>(std::lround(px.y));
    if (x < 0 || y < 0 || x >= mask.cols || y >= mask.rows) continue;
    ++inside;
    on_path += mask.at<std::uint8_t>(y, x) != 0;
  }
  REQUIRE(inside > 10);
  CHECK(on_path == inside);
  // Away from the path (farther than a few pixels from every projected point): no cyan.
  cv::Mat near = cv::Mat::zeros(mask.size(), CV_8U);
  std::vector<cv::Point> line;
  for (const auto& p : scene.planned_path) {
    const cv::Point2d px = aura::twin::to_pixel(twin.render_config(), {p.x(), p.y()});
    line.emplace_back(static_cast<int>(std::lround(px.x)), static_cast<int>(std::lround(px.y)));
  }
  cv::polylines(near, line, false, cv::Scalar(255), 12);
  cv::Mat stray;
  cv::bitwise_and(mask, ~near, stray);
  CHECK(cv::countNonZero(stray) == 0);
}
