#include <algorithm>
#include <cmath>
#include <map>

#include <opencv2/aruco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "auraplug/perception/segmenter.hpp"

namespace aura::perception {
namespace {

Pose pose_from(const cv::Vec3d& rvec, const cv::Vec3d& tvec) {
  cv::Matx33d r;
  cv::Rodrigues(rvec, r);
  // Rotation matrix -> unit quaternion (w, x, y, z), branch on the largest diagonal term.
  double w, x, y, z;
  const double trace = r(0, 0) + r(1, 1) + r(2, 2);
  if (trace > 0) {
    const double s = std::sqrt(trace + 1.0) * 2;
    w = 0.25 * s;
    x = (r(2, 1) - r(1, 2)) / s;
    y = (r(0, 2) - r(2, 0)) / s;
    z = (r(1, 0) - r(0, 1)) / s;
  } else if (r(0, 0) > r(1, 1) && r(0, 0) > r(2, 2)) {
    const double s = std::sqrt(1.0 + r(0, 0) - r(1, 1) - r(2, 2)) * 2;
    w = (r(2, 1) - r(1, 2)) / s;
    x = 0.25 * s;
    y = (r(0, 1) + r(1, 0)) / s;
    z = (r(0, 2) + r(2, 0)) / s;
  } else if (r(1, 1) > r(2, 2)) {
    const double s = std::sqrt(1.0 + r(1, 1) - r(0, 0) - r(2, 2)) * 2;
    w = (r(0, 2) - r(2, 0)) / s;
    x = (r(0, 1) + r(1, 0)) / s;
    y = 0.25 * s;
    z = (r(1, 2) + r(2, 1)) / s;
  } else {
    const double s = std::sqrt(1.0 + r(2, 2) - r(0, 0) - r(1, 1)) * 2;
    w = (r(1, 0) - r(0, 1)) / s;
    x = (r(0, 2) + r(2, 0)) / s;
    y = (r(1, 2) + r(2, 1)) / s;
    z = 0.25 * s;
  }
  if (w < 0) { w = -w; x = -x; y = -y; z = -z; }  // one canonical sign
  return Pose{{tvec[0], tvec[1], tvec[2]}, {w, x, y, z}};
}

Mask quad_mask(const std::vector<cv::Point2f>& corners, double scale, cv::Size frame) {
  cv::Point2f centre(0, 0);
  for (const auto& c : corners) centre += c;
  centre *= 0.25f;
  std::vector<cv::Point> scaled;
  for (const auto& c : corners) {
    const cv::Point2f p = centre + (c - centre) * static_cast<float>(scale);
    scaled.emplace_back(cvRound(p.x), cvRound(p.y));
  }
  const cv::Rect box = cv::boundingRect(scaled) & cv::Rect(cv::Point(0, 0), frame);
  if (box.area() <= 0) return {};
  cv::Mat bits = cv::Mat::zeros(box.size(), CV_8UC1);
  for (auto& p : scaled) p -= box.tl();
  cv::fillConvexPoly(bits, scaled, cv::Scalar(255));
  return Mask{box, bits};
}

}  // namespace

int aruco_dictionary_id(const std::string& name) {
  static const std::map<std::string, int> ids = {
      {"DICT_4X4_50", cv::aruco::DICT_4X4_50},     {"DICT_4X4_100", cv::aruco::DICT_4X4_100},
      {"DICT_4X4_250", cv::aruco::DICT_4X4_250},   {"DICT_4X4_1000", cv::aruco::DICT_4X4_1000},
      {"DICT_5X5_50", cv::aruco::DICT_5X5_50},     {"DICT_5X5_100", cv::aruco::DICT_5X5_100},
      {"DICT_5X5_250", cv::aruco::DICT_5X5_250},   {"DICT_5X5_1000", cv::aruco::DICT_5X5_1000},
      {"DICT_6X6_50", cv::aruco::DICT_6X6_50},     {"DICT_6X6_100", cv::aruco::DICT_6X6_100},
      {"DICT_6X6_250", cv::aruco::DICT_6X6_250},   {"DICT_6X6_1000", cv::aruco::DICT_6X6_1000},
      {"DICT_7X7_50", cv::aruco::DICT_7X7_50},     {"DICT_7X7_100", cv::aruco::DICT_7X7_100},
      {"DICT_7X7_250", cv::aruco::DICT_7X7_250},   {"DICT_7X7_1000", cv::aruco::DICT_7X7_1000},
      {"DICT_ARUCO_ORIGINAL", cv::aruco::DICT_ARUCO_ORIGINAL}};
  const auto it = ids.find(name);
  return it == ids.end() ? -1 : it->second;
}

struct ArucoSegmenter::Impl {
  ArucoSettings settings;
  cv::Ptr<cv::aruco::Dictionary> dictionary;
  cv::Ptr<cv::aruco::DetectorParameters> parameters = cv::aruco::DetectorParameters::create();
  cv::Mat camera_matrix, distortion;
};

ArucoSegmenter::ArucoSegmenter(ArucoSettings settings) : impl_(std::make_unique<Impl>()) {
  const int id = aruco_dictionary_id(settings.dictionary);
  if (id < 0) throw std::invalid_argument("unknown ArUco dictionary \"" + settings.dictionary + "\"");
  impl_->dictionary = cv::aruco::getPredefinedDictionary(id);
  if (settings.camera) {
    const CameraIntrinsics& k = *settings.camera;
    impl_->camera_matrix = (cv::Mat_<double>(3, 3) << k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
    impl_->distortion = k.distortion.empty() ? cv::Mat::zeros(1, 5, CV_64F) : cv::Mat(k.distortion, true).reshape(1, 1);
  }
  impl_->settings = std::move(settings);
}

ArucoSegmenter::~ArucoSegmenter() = default;

std::vector<Detection> ArucoSegmenter::segment(const cv::Mat& bgr) {
  CV_Assert(bgr.type() == CV_8UC3);
  std::vector<std::vector<cv::Point2f>> corners;
  std::vector<int> ids;
  cv::aruco::detectMarkers(bgr, impl_->dictionary, corners, ids, impl_->parameters);
  const ArucoSettings& s = impl_->settings;
  std::vector<cv::Vec3d> rvecs, tvecs;
  const bool with_pose = s.camera && s.marker_length_m && !corners.empty();
  if (with_pose)
    cv::aruco::estimatePoseSingleMarkers(corners, static_cast<float>(*s.marker_length_m), impl_->camera_matrix,
                                         impl_->distortion, rvecs, tvecs);
  std::vector<Detection> out;
  for (std::size_t i = 0; i < ids.size(); ++i) {
    const auto marker = s.markers.find(ids[i]);
    if (marker == s.markers.end()) continue;
    Detection d;
    d.label = marker->second.label;
    d.mask = quad_mask(corners[i], marker->second.scale, bgr.size());
    d.score = 1.0;
    if (with_pose) d.pose = pose_from(rvecs[i], tvecs[i]);
    if (finish_detection(d)) out.push_back(std::move(d));
  }
  // detectMarkers reports in no promised order: sort for deterministic output.
  std::sort(out.begin(), out.end(), [](const Detection& a, const Detection& b) {
    if (a.label != b.label) return a.label < b.label;
    if (a.centroid.x != b.centroid.x) return a.centroid.x < b.centroid.x;
    return a.centroid.y < b.centroid.y;
  });
  return out;
}

}  // namespace aura::perception
