#include "auraplug/observed_progress/hands.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

namespace aura::observed_progress {
namespace {

// How near the body edge a pixel is: larger is nearer.
int edge_nearness(BodyEdge edge, int x, int y, int width, int height) {
  switch (edge) {
    case BodyEdge::bottom: return y;
    case BodyEdge::top: return height - 1 - y;
    case BodyEdge::left: return width - 1 - x;
    case BodyEdge::right: return x;
  }
  return y;
}

struct Blob {
  int label = 0, area = 0;
  int best_edge = -1;
  double entry_sum = 0, entry_n = 0;  // along the edge: mean of the nearest pixels
  cv::Point2d entry, tip;
  double tip_d2 = -1;
};

}  // namespace

std::vector<Hand> HandFinder::find(const cv::Mat& bgr) {
  if (bgr.empty() || bgr.type() != CV_8UC3) throw std::invalid_argument("hands: expected a non-empty BGR8 image");
  const int ds = std::max(1, config_.downscale);
  if (ds > 1) cv::resize(bgr, small_, cv::Size(bgr.cols / ds, bgr.rows / ds), 0, 0, cv::INTER_NEAREST);
  else small_ = bgr;
  cv::cvtColor(small_, hsv_, cv::COLOR_BGR2HSV);
  mask_ = cv::Mat::zeros(hsv_.size(), CV_8U);
  for (const auto& r : config_.ranges) {
    cv::inRange(hsv_, r.lo, r.hi, part_);
    mask_ |= part_;
  }
  const int n = cv::connectedComponentsWithStats(mask_, labels_, stats_, centroids_, 8, CV_32S);
  std::vector<Blob> blobs;
  std::vector<int> index(static_cast<std::size_t>(n), -1);
  for (int i = 1; i < n; ++i) {
    const int area = stats_.at<int>(i, cv::CC_STAT_AREA);
    if (area * ds * ds < config_.min_area_px) continue;
    index[static_cast<std::size_t>(i)] = static_cast<int>(blobs.size());
    Blob blob;
    blob.label = i;
    blob.area = area;
    blobs.push_back(blob);
  }
  if (blobs.empty()) return {};
  const int w = labels_.cols, h = labels_.rows;
  const bool vertical = config_.body_edge == BodyEdge::bottom || config_.body_edge == BodyEdge::top;
  for (int y = 0; y < h; ++y) {  // pass 1: each blob's entry (its pixels nearest the body edge)
    const int* row = labels_.ptr<int>(y);
    for (int x = 0; x < w; ++x) {
      const int b = row[x] > 0 ? index[static_cast<std::size_t>(row[x])] : -1;
      if (b < 0) continue;
      Blob& blob = blobs[static_cast<std::size_t>(b)];
      const int e = edge_nearness(config_.body_edge, x, y, w, h);
      if (e > blob.best_edge) {
        blob.best_edge = e;
        blob.entry_sum = blob.entry_n = 0;
      }
      if (e == blob.best_edge) {
        blob.entry_sum += vertical ? x : y;
        blob.entry_n += 1;
      }
    }
  }
  for (auto& b : blobs) {
    const double along = b.entry_sum / b.entry_n;
    const double across = vertical ? (config_.body_edge == BodyEdge::bottom ? b.best_edge : h - 1 - b.best_edge)
                                   : (config_.body_edge == BodyEdge::right ? b.best_edge : w - 1 - b.best_edge);
    b.entry = vertical ? cv::Point2d(along, across) : cv::Point2d(across, along);
  }
  for (int y = 0; y < h; ++y) {  // pass 2: the fingertip, farthest from the entry
    const int* row = labels_.ptr<int>(y);
    for (int x = 0; x < w; ++x) {
      const int b = row[x] > 0 ? index[static_cast<std::size_t>(row[x])] : -1;
      if (b < 0) continue;
      Blob& blob = blobs[static_cast<std::size_t>(b)];
      const double dx = x - blob.entry.x, dy = y - blob.entry.y, d2 = dx * dx + dy * dy;
      if (d2 > blob.tip_d2) {
        blob.tip_d2 = d2;
        blob.tip = {static_cast<double>(x), static_cast<double>(y)};
      }
    }
  }
  std::sort(blobs.begin(), blobs.end(), [](const Blob& a, const Blob& b) { return a.area > b.area; });
  std::vector<Hand> hands;
  const double scale = ds, centre = ds > 1 ? (ds - 1) / 2.0 : 0.0;
  for (const auto& b : blobs) {
    if (static_cast<int>(hands.size()) >= config_.max_hands) break;
    Hand hand;
    hand.tip = {b.tip.x * scale + centre, b.tip.y * scale + centre};
    hand.entry = {b.entry.x * scale + centre, b.entry.y * scale + centre};
    const cv::Point2d back = hand.entry - hand.tip;
    const double len = std::hypot(back.x, back.y);
    const double offset = std::min(config_.hand_offset_px, len / 2);
    hand.position = len > 0 ? hand.tip + back * (offset / len) : hand.tip;
    hand.area_px = b.area * ds * ds;
    hands.push_back(hand);
  }
  return hands;
}

}  // namespace aura::observed_progress
