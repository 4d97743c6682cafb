#include "auraplug/perception/tracker.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>

#include <opencv2/imgproc.hpp>

namespace aura::perception {
namespace {

double distance(cv::Point2d a, cv::Point2d b) { return std::hypot(a.x - b.x, a.y - b.y); }

bool left_to_right(const Detection& a, const Detection& b) {
  return std::tie(a.centroid.x, a.centroid.y) < std::tie(b.centroid.x, b.centroid.y);
}

struct Pair {
  double distance;
  std::size_t track;
  std::size_t detection;
  bool operator<(const Pair& o) const { return std::tie(distance, track, detection) < std::tie(o.distance, o.track, o.detection); }
};

// Greedy one-to-one matching in globally ascending distance; returns detection index per track (-1 none).
std::vector<long> match_greedy(std::vector<Pair> pairs, std::size_t tracks, std::size_t detections) {
  std::sort(pairs.begin(), pairs.end());
  std::vector<long> of_track(tracks, -1);
  std::vector<bool> taken(detections, false);
  for (const Pair& p : pairs) {
    if (of_track[p.track] >= 0 || taken[p.detection]) continue;
    of_track[p.track] = static_cast<long>(p.detection);
    taken[p.detection] = true;
  }
  return of_track;
}

Mask union_of(const Mask& a, const Mask& b) {
  const cv::Rect box = a.box | b.box;
  Mask out{box, cv::Mat::zeros(box.size(), CV_8UC1)};
  for (const Mask* m : {&a, &b}) {
    cv::Mat roi = out.bits(m->box - box.tl());
    cv::bitwise_or(roi, m->bits, roi);
  }
  return out;
}

// Signed distance from p to the nearest contour: negative inside, positive outside.
double distance_to_contours(const std::vector<std::vector<cv::Point>>& contours, cv::Point2d p) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& contour : contours) {
    const double inside = cv::pointPolygonTest(contour, cv::Point2f(static_cast<float>(p.x), static_cast<float>(p.y)), true);
    best = std::min(best, -inside);
  }
  return best;
}

}  // namespace

const char* to_string(Rule rule) {
  switch (rule) {
    case Rule::none: return "none";
    case Rule::overlap: return "overlap";
    case Rule::centroid: return "centroid";
    case Rule::proximity: return "proximity";
    case Rule::hold: return "hold";
    case Rule::occlusion_hold: return "occlusion_hold";
    case Rule::timeout: return "timeout";
  }
  return "?";
}

std::vector<std::vector<cv::Point>> fill_region(Mask& mask, RegionFill fill) {
  std::vector<std::vector<cv::Point>> contours;
  if (mask.empty()) return contours;
  cv::findContours(mask.bits.clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  mask.bits.setTo(0);
  if (fill == RegionFill::convex_hull && !contours.empty()) {
    std::vector<cv::Point> all;
    for (const auto& contour : contours) all.insert(all.end(), contour.begin(), contour.end());
    std::vector<cv::Point> hull;
    cv::convexHull(all, hull);
    cv::fillConvexPoly(mask.bits, hull, cv::Scalar(255));
    contours = {std::move(hull)};
  } else {
    cv::drawContours(mask.bits, contours, -1, cv::Scalar(255), cv::FILLED);
  }
  for (auto& contour : contours)
    for (auto& point : contour) point += mask.box.tl();
  return contours;
}

double overlap_ratio(const Mask& object, double object_area, const Mask& region) {
  if (object_area <= 0) return 0.0;
  return intersection_area(object, region) / object_area;
}

SceneTracker::SceneTracker(PerceptionConfig config) : config_(std::move(config)) {
  for (const auto& [label, ids] : config_.regions)
    for (const auto& id : ids) {
      RegionState& region = state_.regions[id];
      region.id = id;
      region.label = label;
    }
  for (const auto& [label, ids] : config_.objects)
    for (const auto& id : ids) {
      ObjectState& object = state_.objects[id];
      object.id = id;
      object.label = label;
    }
}

const SceneState& SceneTracker::update(const std::vector<Detection>& detections, std::int64_t timestamp_ns,
                                       std::uint64_t sequence) {
  state_.sequence = sequence;
  state_.timestamp_ns = timestamp_ns;
  state_.unassigned_detections = 0;

  std::vector<cv::Point2d> object_centroids;
  std::map<std::string, std::vector<const Detection*>> object_detections;
  std::map<std::string, std::vector<Detection>> region_detections;
  for (const Detection& d : detections) {
    if (config_.objects.count(d.label)) {
      object_centroids.push_back(d.centroid);
      object_detections[d.label].push_back(&d);
    } else if (config_.regions.count(d.label)) {
      region_detections[d.label].push_back(d);
    }
  }
  for (const auto& [label, ids] : config_.regions) update_regions(ids, std::move(region_detections[label]), object_centroids);
  for (const auto& [label, ids] : config_.objects) update_objects(ids, object_detections[label]);
  for (auto& [id, object] : state_.objects) {
    if (object.visible) {
      assign(object);
    } else if (object.ever_seen) {
      const double unseen_s = static_cast<double>(timestamp_ns - object.last_seen_ns) * 1e-9;
      if (config_.occlusion_timeout_s && unseen_s > *config_.occlusion_timeout_s) {
        object.location = "unknown";
        object.rule = Rule::timeout;
      } else if (object.rule != Rule::timeout) {
        object.rule = Rule::occlusion_hold;
      }
      object.distance_px = -1.0;
    }
  }
  return state_;
}

void SceneTracker::adopt_region_mask(RegionState& region, Detection detection,
                                     std::vector<std::vector<cv::Point>> contours) {
  region.visible = true;
  region.last_seen_ns = state_.timestamp_ns;
  region.score = detection.score;
  if (region.initialized && detection.area < config_.region_occlusion_ratio * region.area) {
    region.mask_held = true;
    return;
  }
  region.mask_held = false;
  region.initialized = true;
  region.mask = std::move(detection.mask);
  region.area = detection.area;
  region.centroid = detection.centroid;
  region.contours = std::move(contours);
}

namespace {

// On first sight, the storage region is the detection holding the most object centroids
// (then the largest, then the leftmost).
std::size_t storage_candidate(const std::vector<Detection>& detections, const std::vector<cv::Point2d>& object_centroids) {
  std::size_t best = 0;
  std::tuple<int, double, double> best_key{-1, 0.0, 0.0};
  for (std::size_t d = 0; d < detections.size(); ++d) {
    int count = 0;
    for (const auto& c : object_centroids)
      if (detections[d].mask.contains(cv::Point(cvRound(c.x), cvRound(c.y)))) ++count;
    const std::tuple<int, double, double> key{count, detections[d].area, -detections[d].centroid.x};
    if (key > best_key) {
      best_key = key;
      best = d;
    }
  }
  return best;
}

// The known region whose box overlaps the fragment's, nearest by centroid; regions.size() when none.
template <class Region>
std::size_t nearest_overlapping(const std::vector<Region*>& regions, const Detection& fragment) {
  std::size_t target = regions.size();
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t t = 0; t < regions.size(); ++t) {
    if (!regions[t]->initialized || (regions[t]->mask.box & fragment.mask.box).area() <= 0) continue;
    const double dist = distance(regions[t]->centroid, fragment.centroid);
    if (dist < best) {
      best = dist;
      target = t;
    }
  }
  return target;
}

}  // namespace

void SceneTracker::update_regions(const std::vector<std::string>& ids,
                                  std::vector<Detection> detections, const std::vector<cv::Point2d>& object_centroids) {
  std::vector<RegionState*> regions;
  for (const auto& id : ids) {
    RegionState& r = state_.regions[id];
    r.visible = false;
    r.mask_held = false;
    regions.push_back(&r);
  }
  // Masks completed before any decision: containment counts and matching use the full extent.
  std::vector<std::vector<std::vector<cv::Point>>> outlines(detections.size());
  for (std::size_t d = 0; d < detections.size(); ++d) {
    outlines[d] = fill_region(detections[d].mask, config_.region_fill);
    finish_detection(detections[d]);
  }

  std::vector<bool> used(detections.size(), false);
  std::vector<Mask> merged(regions.size());  // new mask per region this frame
  std::vector<Detection> chosen(regions.size());
  std::vector<std::vector<std::vector<cv::Point>>> chosen_outline(regions.size());
  std::vector<bool> has(regions.size(), false), merged_into(regions.size(), false);
  auto choose = [&](std::size_t t, std::size_t d) {
    chosen[t] = detections[d];
    chosen_outline[t] = outlines[d];
    has[t] = true;
  };

  const bool any_known = std::any_of(regions.begin(), regions.end(), [](const RegionState* r) { return r->initialized; });
  if (any_known) {
    std::vector<Pair> pairs;
    for (std::size_t t = 0; t < regions.size(); ++t)
      if (regions[t]->initialized)
        for (std::size_t d = 0; d < detections.size(); ++d)
          pairs.push_back({distance(regions[t]->centroid, detections[d].centroid), t, d});
    const auto of_track = match_greedy(std::move(pairs), regions.size(), detections.size());
    for (std::size_t t = 0; t < regions.size(); ++t) {
      if (of_track[t] < 0) continue;
      used[of_track[t]] = true;
      choose(t, static_cast<std::size_t>(of_track[t]));
    }
  } else if (!detections.empty()) {
    const std::string storage = config_.storage_region.value_or("");
    const auto storage_at = std::find(ids.begin(), ids.end(), storage);
    if (storage_at != ids.end()) {
      const std::size_t best = storage_candidate(detections, object_centroids);
      const std::size_t t = static_cast<std::size_t>(storage_at - ids.begin());
      used[best] = true;
      choose(t, best);
    }
  }

  // Leftovers: never-seen ids first (configuration order, left to right), then fragments.
  std::vector<std::size_t> leftover;
  for (std::size_t d = 0; d < detections.size(); ++d)
    if (!used[d]) leftover.push_back(d);
  std::sort(leftover.begin(), leftover.end(),
            [&](std::size_t a, std::size_t b) { return left_to_right(detections[a], detections[b]); });
  std::size_t next = 0;
  for (std::size_t t = 0; t < regions.size() && next < leftover.size(); ++t) {
    if (regions[t]->initialized || has[t]) continue;
    choose(t, leftover[next++]);
  }
  for (; next < leftover.size(); ++next) {
    const Detection& fragment = detections[leftover[next]];
    const std::size_t target = nearest_overlapping(regions, fragment);
    if (target == regions.size()) {
      ++state_.unassigned_detections;
      continue;
    }
    if (has[target]) {
      chosen[target].mask = union_of(chosen[target].mask, fragment.mask);
      chosen[target].score = std::max(chosen[target].score, fragment.score);
      merged_into[target] = true;
    } else {
      choose(target, leftover[next]);
    }
  }
  for (std::size_t t = 0; t < regions.size(); ++t) {
    if (!has[t]) continue;
    if (merged_into[t]) {  // the union of fragments is completed as one region
      chosen_outline[t] = fill_region(chosen[t].mask, config_.region_fill);
      finish_detection(chosen[t]);
    }
    adopt_region_mask(*regions[t], std::move(chosen[t]), std::move(chosen_outline[t]));
  }
}

void SceneTracker::update_objects(const std::vector<std::string>& ids, const std::vector<const Detection*>& detections) {
  std::vector<ObjectState*> tracks;
  for (const auto& id : ids) tracks.push_back(&state_.objects[id]);

  std::vector<Pair> pairs;
  for (std::size_t t = 0; t < tracks.size(); ++t) {
    const ObjectState& o = *tracks[t];
    if (!o.ever_seen) continue;
    const double steps = static_cast<double>(std::min(o.frames_unseen + 1, kMaxCoastFrames));
    const cv::Point2d predicted = o.centroid + o.velocity * steps;
    for (std::size_t d = 0; d < detections.size(); ++d) {
      const double dist = distance(predicted, detections[d]->centroid);
      if (!config_.identity_max_jump_px || dist <= *config_.identity_max_jump_px) pairs.push_back({dist, t, d});
    }
  }
  std::vector<long> of_track = match_greedy(std::move(pairs), tracks.size(), detections.size());

  std::vector<bool> used(detections.size(), false);
  for (long d : of_track)
    if (d >= 0) used[d] = true;
  std::vector<std::size_t> leftover;
  for (std::size_t d = 0; d < detections.size(); ++d)
    if (!used[d]) leftover.push_back(d);
  std::sort(leftover.begin(), leftover.end(),
            [&](std::size_t a, std::size_t b) { return left_to_right(*detections[a], *detections[b]); });
  std::size_t next = 0;
  for (std::size_t t = 0; t < tracks.size() && next < leftover.size(); ++t)
    if (!tracks[t]->ever_seen && of_track[t] < 0) of_track[t] = static_cast<long>(leftover[next++]);
  state_.unassigned_detections += leftover.size() - next;

  for (std::size_t t = 0; t < tracks.size(); ++t) {
    ObjectState& o = *tracks[t];
    if (of_track[t] < 0) {
      o.visible = false;
      if (o.ever_seen) ++o.frames_unseen;
      continue;
    }
    const Detection& d = *detections[of_track[t]];
    if (o.ever_seen && o.frames_unseen < kMaxCoastFrames) {
      const cv::Point2d measured = (d.centroid - o.centroid) / static_cast<double>(o.frames_unseen + 1);
      o.velocity = 0.5 * o.velocity + 0.5 * measured;
    } else {
      o.velocity = {0.0, 0.0};
    }
    o.ever_seen = true;
    o.visible = true;
    o.frames_unseen = 0;
    o.mask = d.mask;
    o.area = d.area;
    o.centroid = d.centroid;
    o.score = d.score;
    o.pose = d.pose;
    o.last_seen_ns = state_.timestamp_ns;
  }
}

void SceneTracker::assign(ObjectState& object) const {
  object.distance_px = -1.0;
  object.overlap = 0.0;
  object.overlap_region.clear();
  const RegionState* best_overlap = nullptr;
  for (const auto& [id, region] : state_.regions) {
    if (!region.initialized) continue;
    const double rho = overlap_ratio(object.mask, object.area, region.mask);
    if (rho > object.overlap) {
      object.overlap = rho;
      best_overlap = &region;
    }
  }
  if (best_overlap) object.overlap_region = best_overlap->id;
  if (best_overlap && object.overlap >= config_.min_overlap) {
    object.location = best_overlap->id;
    object.rule = Rule::overlap;
    return;
  }
  const cv::Point centre(cvRound(object.centroid.x), cvRound(object.centroid.y));
  const RegionState* containing = nullptr;
  double containing_rho = -1.0;
  for (const auto& [id, region] : state_.regions) {
    if (!region.initialized || !region.mask.contains(centre)) continue;
    const double rho = overlap_ratio(object.mask, object.area, region.mask);
    if (rho > containing_rho) {
      containing_rho = rho;
      containing = &region;
    }
  }
  if (containing) {
    object.location = containing->id;
    object.rule = Rule::centroid;
    return;
  }
  const RegionState* nearest = nullptr;
  double nearest_distance = std::numeric_limits<double>::infinity();
  for (const auto& [id, region] : state_.regions) {
    if (!region.initialized) continue;
    const double dist = std::max(0.0, distance_to_contours(region.contours, object.centroid));
    if (dist < nearest_distance) {
      nearest_distance = dist;
      nearest = &region;
    }
  }
  if (nearest && nearest_distance <= config_.proximity_max_px) {
    object.location = nearest->id;
    object.rule = Rule::proximity;
    object.distance_px = nearest_distance;
    return;
  }
  object.rule = Rule::hold;  // location: the most recent definitive assignment (or "unknown")
}

}  // namespace aura::perception
