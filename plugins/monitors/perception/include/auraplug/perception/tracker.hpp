// auraplug/perception/tracker.hpp -- task-specific spatial reasoning over generic detections
// (paper §3.3.2), driven by configuration only.
//
// Per frame, SceneTracker::update():
// 1. Regions. Region masks are completed first (region_fill: convex hull or holes only),
//    since an object on a table punches a hole or a notch in the table's mask. The first frame with detections of a region label
//    initialises it: the detection holding the most object centroids becomes the
//    configured storage region (ties: larger area, then leftmost), the others take the
//    remaining ids in configuration order, left to right. Later frames match detections to
//    known regions one-to-one by nearest centroid (globally ascending distance); a leftover
//    detection takes a never-seen id, or is merged into the region whose last box it
//    touches (a table split by an arm), or is dropped. A region detected with less than
//    region_occlusion_ratio of its previous area keeps its previous mask (mask_held); a
//    region not detected keeps its last mask.
// 2. Identity. Detections of an object label are matched to that label's tracks by
//    position continuity: each seen track predicts centroid + velocity * frames since seen
//    (coasting at most kMaxCoastFrames), pairs are taken in ascending distance (gated by
//    identity_max_jump_px when set); leftover detections start never-seen tracks in
//    configuration order, left to right.
// 3. Assignment of each visible object, first rule that holds:
//      overlap    ρ(B,T) = |M_B ∩ M_T| / |M_B| (Eq. 7) of the best region >= min_overlap
//      centroid   the object's centroid lies in a region mask
//      proximity  the nearest region contour within proximity_max_px
//      hold       nothing matched: keep the most recent definitive location
//    An object not detected keeps its location (occlusion_hold) until occlusion_timeout_s
//    has passed since it was last seen, then becomes "unknown" (timeout).
// Deterministic: same detections in the same order give the same state.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "auraplug/perception/config.hpp"
#include "auraplug/perception/types.hpp"

namespace aura::perception {

enum class Rule { none, overlap, centroid, proximity, hold, occlusion_hold, timeout };
const char* to_string(Rule rule);

struct RegionState {
  std::string id;
  std::string label;
  bool initialized = false;  // detected at least once
  bool visible = false;      // detected in this frame
  bool mask_held = false;    // detected, but too small: the previous mask was kept
  Mask mask;                 // completed per region_fill
  double area = 0.0;
  cv::Point2d centroid;
  std::vector<std::vector<cv::Point>> contours;  // outer contours of mask, frame coordinates
  double score = 0.0;
  std::int64_t last_seen_ns = 0;
};

struct ObjectState {
  std::string id;
  std::string label;
  bool ever_seen = false;
  bool visible = false;           // detected in this frame
  Mask mask;                      // last detected mask
  double area = 0.0;
  cv::Point2d centroid;
  double score = 0.0;             // of the latest detection
  std::optional<Pose> pose;
  std::string location = "unknown";  // a region id or "unknown"
  Rule rule = Rule::none;         // what decided `location` in this frame
  double overlap = 0.0;           // ρ with overlap_region, from the last frame the object was seen
  std::string overlap_region;     // the best-overlapping region ("" when none overlaps)
  double distance_px = -1.0;      // proximity rule: distance to the chosen region; else -1
  std::int64_t last_seen_ns = 0;
  std::uint64_t frames_unseen = 0;
  cv::Point2d velocity;           // px per frame, smoothed
};

struct SceneState {
  std::uint64_t sequence = 0;
  std::int64_t timestamp_ns = 0;
  std::map<std::string, RegionState> regions;
  std::map<std::string, ObjectState> objects;
  std::size_t unassigned_detections = 0;  // detections no region or object took this frame
};

class SceneTracker {
 public:
  static constexpr std::uint64_t kMaxCoastFrames = 10;

  explicit SceneTracker(PerceptionConfig config);

  // Folds one frame's detections (any labels; unconfigured ones are ignored) into the state.
  const SceneState& update(const std::vector<Detection>& detections, std::int64_t timestamp_ns,
                           std::uint64_t sequence);
  const SceneState& state() const { return state_; }
  const PerceptionConfig& config() const { return config_; }

 private:
  void update_regions(const std::vector<std::string>& ids,
                      std::vector<Detection> detections, const std::vector<cv::Point2d>& object_centroids);
  void update_objects(const std::vector<std::string>& ids, const std::vector<const Detection*>& detections);
  void assign(ObjectState& object) const;
  void adopt_region_mask(RegionState& region, Detection detection, std::vector<std::vector<cv::Point>> contours);

  PerceptionConfig config_;
  SceneState state_;
};

// Completes a region mask in place (RegionFill::holes: everything inside its outer contours;
// convex_hull: the convex hull of all its pixels) and returns the outline(s) of the result
// in frame coordinates.
std::vector<std::vector<cv::Point>> fill_region(Mask& mask, RegionFill fill);

// ρ(B, T) of Eq. 7: |M_B ∩ M_T| / |M_B|; 0 for an empty object mask.
double overlap_ratio(const Mask& object, double object_area, const Mask& region);

}  // namespace aura::perception
