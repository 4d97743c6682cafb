// auraplug/perception/evidence.hpp -- from tracked scene state to world-model evidence.
//
// A patch has the shape the world model parses (aura/world/evidence.hpp):
//   {"objects": {"resin_bottle": {"location": "workplace"}},      only scene ids and fields
//    "confidence": 0.93,                                          lowest score of those objects
//    "x-perception": {"frame": 17, "full": false,
//        "objects": {"resin_bottle": {"region": "workplace", "rule": "overlap", "overlap": 0.83,
//                    "overlap_region": "workplace", "box": [x, y, w, h], "centroid": [x, y],
//                    "score": 0.97, "visible": true, "label": "bottle",
//                    "mask": {"size": [h, w], "counts": "<COCO RLE of the box-cropped mask>"}}},
//        "regions": {"workplace": {"box": [...], "centroid": [...], "area": 5120, "visible": true,
//                    "mask_held": false, "score": 1.0, "label": "table", "mask": {...}}},
//        "unassigned_detections": 0, "overlay": "/run/overlays/perception_00000017.png"}}
// x-perception is merged key-wise (RFC 7386) by the world model, so each entry is whole.
// Only changes are sent: "objects" lists objects whose location changed; x-perception lists
// objects whose location, rule, visibility or best-overlap region changed and regions whose
// visibility or mask_held changed. Every full_refresh_frames frames (and on the first
// patch) everything seen so far is sent ("full": true). Never-seen objects are left out.
#pragma once

#include <map>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "auraplug/perception/tracker.hpp"

namespace aura::perception {

nlohmann::json object_entry(const ObjectState& object);
nlohmann::json region_entry(const RegionState& region);

class EvidenceBuilder {
 public:
  explicit EvidenceBuilder(int full_refresh_frames) : full_refresh_frames_(full_refresh_frames) {}

  // The patch for this frame, or nullopt when nothing changed and no refresh is due.
  // `overlay_path` (may be empty) names the overlay image written for this frame.
  std::optional<nlohmann::json> build(const SceneState& state, const std::string& overlay_path = {});

 private:
  struct ObjectKey {
    std::string location, rule, overlap_region;
    bool visible = false;
    bool operator==(const ObjectKey&) const = default;
  };
  struct RegionKey {
    bool visible = false, mask_held = false;
    bool operator==(const RegionKey&) const = default;
  };

  int full_refresh_frames_;
  bool first_ = true;
  int frames_since_full_ = 0;
  std::map<std::string, ObjectKey> objects_sent_;
  std::map<std::string, RegionKey> regions_sent_;
};

}  // namespace aura::perception
