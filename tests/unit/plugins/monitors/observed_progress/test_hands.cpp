// The observed_progress monitor's hand finder on synthetic overhead frames: arms drawn in a
// skin colour coming in from an image edge, with other colours that must not count.
#include <catch2/catch.hpp>

#include <opencv2/imgproc.hpp>

#include "auraplug/observed_progress/hands.hpp"

using aura::observed_progress::BodyEdge;
using aura::observed_progress::HandConfig;
using aura::observed_progress::HandFinder;

namespace {

cv::Scalar bgr_of_hsv(int h, int s, int v) {
  cv::Mat px(1, 1, CV_8UC3, cv::Scalar(h, s, v)), out;
  cv::cvtColor(px, out, cv::COLOR_HSV2BGR);
  const auto c = out.at<cv::Vec3b>(0, 0);
  return {static_cast<double>(c[0]), static_cast<double>(c[1]), static_cast<double>(c[2])};
}

HandConfig skin(BodyEdge edge = BodyEdge::bottom) {
  HandConfig c;
  c.ranges.push_back({cv::Scalar(3, 60, 170), cv::Scalar(18, 150, 255)});
  c.min_area_px = 80;
  c.body_edge = edge;
  c.hand_offset_px = 12;
  return c;
}

// An arm from `from` (at an image edge) to a hand disc at `hand`.
void arm(cv::Mat& img, cv::Point from, cv::Point hand) {
  const cv::Scalar colour = bgr_of_hsv(10, 100, 225);
  cv::line(img, from, hand, colour, 20);
  cv::circle(img, hand, 14, colour, cv::FILLED);
}

double dist(cv::Point2d a, cv::Point2d b) { return std::hypot(a.x - b.x, a.y - b.y); }

}  // namespace

TEST_CASE("two arms from the bottom edge: each hand at its palm, the reaching one first") {
  cv::Mat img(360, 640, CV_8UC3, cv::Scalar(60, 60, 60));
  cv::rectangle(img, {160, 200}, {380, 350}, bgr_of_hsv(15, 200, 150), cv::FILLED);  // the table: not skin
  cv::rectangle(img, {330, 298}, {370, 338}, bgr_of_hsv(25, 50, 235), cv::FILLED);   // fibreglass: not skin
  arm(img, {240, 359}, {250, 240});
  arm(img, {330, 359}, {330, 334});
  for (int downscale : {1, 2}) {
    INFO("downscale " << downscale);
    auto config = skin();
    config.downscale = downscale;
    HandFinder finder(config);
    const auto hands = finder.find(img);
    REQUIRE(hands.size() == 2);
    CHECK(dist(hands[0].position, {250, 240}) < 6.0);  // the long arm: larger blob
    CHECK(hands[0].tip.y < 232);                       // the fingertip is beyond the palm
    CHECK(hands[0].entry.y > 350);                     // where it comes in
    CHECK(dist(hands[1].position, {330, 334}) < 6.0);
  }
}

TEST_CASE("the body edge decides which end of an arm is the hand") {
  cv::Mat img(360, 640, CV_8UC3, cv::Scalar(60, 60, 60));
  arm(img, {0, 180}, {200, 150});
  HandFinder from_left(skin(BodyEdge::left));
  auto hands = from_left.find(img);
  REQUIRE(hands.size() == 1);
  CHECK(dist(hands[0].position, {200, 150}) < 6.0);
  HandFinder from_right(skin(BodyEdge::right));  // the person at the right edge: the far end is the hand
  hands = from_right.find(img);
  REQUIRE(hands.size() == 1);
  CHECK(hands[0].position.x < 20);
}

TEST_CASE("blobs under min_area_px, other colours and an empty image give no hand; a bad image is refused") {
  cv::Mat img(360, 640, CV_8UC3, cv::Scalar(60, 60, 60));
  cv::circle(img, {100, 100}, 3, bgr_of_hsv(10, 100, 225), cv::FILLED);  // ~29 px
  cv::circle(img, {300, 100}, 30, bgr_of_hsv(55, 220, 220), cv::FILLED); // a green bottle
  HandFinder finder(skin());
  CHECK(finder.find(img).empty());
  auto config = skin();
  config.ranges = {{cv::Scalar(50, 120, 100), cv::Scalar(70, 255, 255)}};  // sleeves of the bottle's green
  HandFinder green(config);
  CHECK(green.find(img).size() == 1);
  CHECK_THROWS_WITH(finder.find(cv::Mat()), Catch::Contains("BGR8"));
  CHECK_THROWS_WITH(finder.find(cv::Mat(10, 10, CV_8UC1)), Catch::Contains("BGR8"));
}
