// The ArUco backend on markers drawn with cv::aruco::drawMarker: identity, pose, masks.
#include <catch2/catch.hpp>
#include <opencv2/aruco.hpp>
#include <opencv2/imgproc.hpp>

#include "auraplug/perception/config.hpp"
#include "auraplug/perception/segmenter.hpp"
#include "auraplug/perception/tracker.hpp"

using namespace aura::perception;

namespace {

void put_marker(cv::Mat& image, int id, cv::Point centre, int side) {
  const auto dictionary = cv::aruco::getPredefinedDictionary(cv::aruco::DICT_4X4_50);
  cv::Mat marker;
  cv::aruco::drawMarker(dictionary, id, side, marker, 1);
  const int quiet = side / 4;
  cv::rectangle(image, cv::Rect(centre.x - side / 2 - quiet, centre.y - side / 2 - quiet, side + 2 * quiet, side + 2 * quiet),
                cv::Scalar(255, 255, 255), cv::FILLED);
  cv::Mat bgr;
  cv::cvtColor(marker, bgr, cv::COLOR_GRAY2BGR);
  bgr.copyTo(image(cv::Rect(centre.x - side / 2, centre.y - side / 2, side, side)));
}

nlohmann::json aruco_config() {
  return nlohmann::json::parse(R"({
    "backend": "aruco",
    "aruco": {"dictionary": "DICT_4X4_50",
              "markers": {"3": {"label": "table_marker", "scale": 3.0}, "7": {"label": "resin_marker"}},
              "marker_length_m": 0.05,
              "camera": {"fx": 600, "fy": 600, "cx": 320, "cy": 240}},
    "regions": {"table_marker": ["workplace"]},
    "objects": {"resin_marker": ["resin_bottle"]}
  })");
}

}  // namespace

TEST_CASE("ArUco markers give identity, a mask and a 6-DOF pose") {
  cv::Mat image(480, 640, CV_8UC3, cv::Scalar(90, 90, 90));
  put_marker(image, 7, {200, 240}, 80);
  put_marker(image, 3, {470, 300}, 60);
  put_marker(image, 12, {560, 90}, 50);  // not configured: ignored
  ArucoSegmenter segmenter(parse_config(aruco_config()).aruco);
  const auto detections = segmenter.segment(image);
  REQUIRE(detections.size() == 2);
  const Detection& resin = detections[0].label == "resin_marker" ? detections[0] : detections[1];
  const Detection& table = detections[0].label == "resin_marker" ? detections[1] : detections[0];
  CHECK(resin.label == "resin_marker");
  CHECK(table.label == "table_marker");
  CHECK(resin.centroid.x == Approx(199.5).margin(1.5));
  CHECK(resin.centroid.y == Approx(239.5).margin(1.5));
  CHECK(resin.area == Approx(80.0 * 80.0).epsilon(0.05));
  CHECK(table.area == Approx(180.0 * 180.0).epsilon(0.05));  // scaled 3x about its centre

  // Fronto-parallel marker 80 px wide, 5 cm, f = 600 px: z = 600 * 0.05 / 80 = 0.375 m.
  REQUIRE(resin.pose);
  CHECK(resin.pose->position[2] == Approx(0.375).epsilon(0.03));
  CHECK(resin.pose->position[0] == Approx((199.5 - 320) * 0.375 / 600).margin(0.003));
  CHECK(resin.pose->position[1] == Approx(0.0).margin(0.003));
  // The marker faces the camera: its z axis points back at it, a half-turn about x.
  const auto& q = resin.pose->orientation;
  CHECK(std::abs(q[1]) == Approx(1.0).margin(0.02));
  CHECK(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3] == Approx(1.0).margin(1e-9));
}

TEST_CASE("ArUco detections go through the same spatial reasoning") {
  const PerceptionConfig config = parse_config(aruco_config());
  ArucoSegmenter segmenter(config.aruco);
  SceneTracker tracker(config);
  auto frame_with_resin_at = [](cv::Point resin) {
    cv::Mat image(480, 640, CV_8UC3, cv::Scalar(90, 90, 90));
    put_marker(image, 3, {470, 300}, 60);  // the workplace spans 380..560 x 210..390
    put_marker(image, 7, resin, 40);
    return image;
  };
  auto s = tracker.update(segmenter.segment(frame_with_resin_at({150, 100})), 0, 1);
  CHECK(s.objects.at("resin_bottle").rule == Rule::hold);  // far from every region
  CHECK(s.objects.at("resin_bottle").location == "unknown");
  s = tracker.update(segmenter.segment(frame_with_resin_at({520, 300})), 100, 2);
  CHECK(s.objects.at("resin_bottle").rule == Rule::overlap);
  CHECK(s.objects.at("resin_bottle").location == "workplace");
  CHECK(s.objects.at("resin_bottle").pose.has_value());
}

TEST_CASE("an unknown dictionary is refused") {
  ArucoSettings settings;
  settings.dictionary = "DICT_3X3_9";
  CHECK_THROWS_AS(ArucoSegmenter(settings), std::invalid_argument);
  CHECK(aruco_dictionary_id("DICT_6X6_250") == cv::aruco::DICT_6X6_250);
}
