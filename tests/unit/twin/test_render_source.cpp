// The renderer (colours perception's colour backend is configured for) and twin specs.
#include <catch2/catch.hpp>

#include <filesystem>
#include <functional>

#include <opencv2/imgproc.hpp>

#include "aura/eval/track.hpp"
#include "aura/twin/episode.hpp"
#include "aura/twin/renderer.hpp"
#include "aura/twin/source.hpp"
#include "temp_dir.hpp"
#include "twin_fixture.hpp"

namespace fs = std::filesystem;
using aura::twin::RobotMode;

namespace {

// Pixels within an HSV range (the profile's perception ranges).
int count_in(const cv::Mat& bgr, cv::Scalar lo, cv::Scalar hi) {
  cv::Mat hsv, mask;
  cv::cvtColor(bgr, hsv, cv::COLOR_BGR2HSV);
  cv::inRange(hsv, lo, hi, mask);
  return cv::countNonZero(mask);
}

std::size_t hash_of(const cv::Mat& m) {
  return std::hash<std::string_view>{}(std::string_view(reinterpret_cast<const char*>(m.data), m.total() * m.elemSize()));
}

}  // namespace

TEST_CASE("the rendered workspace shows both tables and both bottles in perception's colour ranges") {
  aura::twin::Twin twin(aura::test::hand_layup(), aura::test::hand_layup_script(), {});
  twin.advance();
  aura::twin::Renderer renderer(twin.script(), twin.render_config());
  cv::Mat frame;
  renderer.render(twin.scene(), frame);
  REQUIRE(frame.cols == 640);
  REQUIRE(frame.rows == 360);
  // tasks/hand_layup/task_profile.json: table H 5-25 S 140-255 V 80-180; bottle H 50-70 S>=120 V>=100.
  const int table = count_in(frame, {5, 140, 80}, {25, 255, 180});
  const int bottle = count_in(frame, {50, 120, 100}, {70, 255, 255});
  CHECK(table > 2 * 2000);
  CHECK(bottle > 2 * 150);
  CHECK(bottle < 2 * 600);
  const int skin = count_in(frame, {0, 60, 200}, {20, 140, 255});
  CHECK(skin > 100);  // the arms are drawn
}

TEST_CASE("rendering is pure: the same scene gives the same pixels, a moved hand other ones") {
  aura::twin::Twin twin(aura::test::hand_layup(), aura::test::hand_layup_script(), {});
  twin.advance();
  aura::twin::Renderer renderer(twin.script(), twin.render_config());
  cv::Mat a, b, c;
  renderer.render(twin.scene(), a);
  renderer.render(twin.scene(), b);
  CHECK(hash_of(a) == hash_of(b));
  auto moved = twin.scene();
  moved.hands[0][1] += 0.05;
  renderer.render(moved, c);
  CHECK(hash_of(a) != hash_of(c));
}

TEST_CASE("the robot arm is drawn where forward kinematics puts it") {
  aura::twin::Twin twin(aura::test::hand_layup(), aura::test::hand_layup_script(), {});
  twin.advance();
  aura::twin::Renderer renderer(twin.script(), twin.render_config());
  cv::Mat frame;
  renderer.render(twin.scene(), frame);
  const auto points = aura::twin::arm_points(twin.scene().joints);
  // The flange of the home pose (named position "home": -0.4872, -0.1092).
  CHECK(points[6].x() == Approx(-0.4872).margin(0.01));
  CHECK(points[6].y() == Approx(-0.1092).margin(0.01));
  const cv::Point2d px = aura::twin::to_pixel(twin.render_config(), {points[3].x(), points[3].y()});
  const cv::Vec3b c = frame.at<cv::Vec3b>(static_cast<int>(px.y), static_cast<int>(px.x));
  CHECK(c[0] == c[1]);  // grey: the arm, not a table
  CHECK(c[1] == c[2]);
}

TEST_CASE("twin specs: keys parsed, mistakes named") {
  const auto spec = aura::twin::parse_twin_spec("twin:seed=3,fps=2.5,size=320x180,robot=none");
  CHECK(*spec.options.seed == 3);
  CHECK(*spec.options.fps == 2.5);
  CHECK(*spec.options.width == 320);
  CHECK(spec.options.robot == RobotMode::none);
  CHECK_THROWS_WITH(aura::twin::parse_twin_spec("twin:fps=0"), Catch::Contains("fps=0 is not a rate"));
  CHECK_THROWS_WITH(aura::twin::parse_twin_spec("twin:colour=red"), Catch::Contains("unknown key \"colour\""));
  CHECK_THROWS_WITH(aura::twin::parse_twin_spec("twin:seed"), Catch::Contains("is not key=value"));
  CHECK_THROWS_WITH(aura::twin::open_twin_source("twin", nullptr), Catch::Contains("needs the task"));
}

