#include "auraplug/perception/evidence.hpp"

#include <algorithm>
#include <cmath>

#include "auraplug/perception/wire.hpp"

namespace aura::perception {
namespace {

double rounded(double value, double step) { return std::round(value / step) * step; }

nlohmann::json box_json(const cv::Rect& box) { return {box.x, box.y, box.width, box.height}; }
nlohmann::json point_json(cv::Point2d p) { return {rounded(p.x, 0.1), rounded(p.y, 0.1)}; }

nlohmann::json mask_json(const Mask& mask) {
  if (mask.empty()) return nullptr;
  const Rle rle = rle_encode(mask.bits);
  return {{"size", {rle.height, rle.width}}, {"counts", rle_counts_to_string(rle.counts)}};
}

}  // namespace

nlohmann::json object_entry(const ObjectState& o) {
  nlohmann::json e = {{"label", o.label},
                      {"region", o.location},
                      {"rule", to_string(o.rule)},
                      {"overlap", rounded(o.overlap, 1e-4)},
                      {"overlap_region", o.overlap_region.empty() ? nlohmann::json(nullptr) : nlohmann::json(o.overlap_region)},
                      {"box", box_json(o.mask.box)},
                      {"centroid", point_json(o.centroid)},
                      {"score", rounded(o.score, 1e-4)},
                      {"visible", o.visible},
                      {"last_seen_s", rounded(static_cast<double>(o.last_seen_ns) * 1e-9, 1e-3)},
                      {"mask", mask_json(o.mask)}};
  if (o.distance_px >= 0) e["distance_px"] = rounded(o.distance_px, 0.1);
  if (o.pose)
    e["pose"] = {{"position", {rounded(o.pose->position[0], 1e-5), rounded(o.pose->position[1], 1e-5),
                               rounded(o.pose->position[2], 1e-5)}},
                 {"orientation", {rounded(o.pose->orientation[0], 1e-6), rounded(o.pose->orientation[1], 1e-6),
                                  rounded(o.pose->orientation[2], 1e-6), rounded(o.pose->orientation[3], 1e-6)}}};
  return e;
}

nlohmann::json region_entry(const RegionState& r) {
  return {{"label", r.label},
          {"box", box_json(r.mask.box)},
          {"centroid", point_json(r.centroid)},
          {"area", r.area},
          {"visible", r.visible},
          {"mask_held", r.mask_held},
          {"score", rounded(r.score, 1e-4)},
          {"mask", mask_json(r.mask)}};
}

std::optional<nlohmann::json> EvidenceBuilder::build(const SceneState& state, const std::string& overlay_path) {
  ++frames_since_full_;
  const bool full = first_ || (full_refresh_frames_ > 0 && frames_since_full_ >= full_refresh_frames_);
  nlohmann::json locations = nlohmann::json::object();
  nlohmann::json objects = nlohmann::json::object();
  nlohmann::json regions = nlohmann::json::object();
  double confidence = 1.0;

  for (const auto& [id, o] : state.objects) {
    if (o.rule == Rule::none) continue;
    const ObjectKey key{o.location, to_string(o.rule), o.overlap_region, o.visible};
    const auto sent = objects_sent_.find(id);
    const bool location_changed = sent == objects_sent_.end() || sent->second.location != o.location;
    if (full || location_changed) {
      locations[id] = {{"location", o.location}};
      confidence = std::min(confidence, o.rule == Rule::timeout ? 1.0 : o.score);
    }
    if (full || sent == objects_sent_.end() || !(sent->second == key)) objects[id] = object_entry(o);
    objects_sent_[id] = key;
  }
  for (const auto& [id, r] : state.regions) {
    if (!r.initialized) continue;
    const RegionKey key{r.visible, r.mask_held};
    const auto sent = regions_sent_.find(id);
    if (full || sent == regions_sent_.end() || !(sent->second == key)) regions[id] = region_entry(r);
    regions_sent_[id] = key;
  }
  if (!full && objects.empty() && regions.empty()) return std::nullopt;

  nlohmann::json section = {{"frame", state.sequence},
                            {"full", full},
                            {"unassigned_detections", state.unassigned_detections}};
  if (!objects.empty()) section["objects"] = std::move(objects);
  if (!regions.empty()) section["regions"] = std::move(regions);
  if (!overlay_path.empty()) section["overlay"] = overlay_path;
  nlohmann::json patch = {{"x-perception", std::move(section)}};
  if (!locations.empty()) {
    patch["objects"] = std::move(locations);
    patch["confidence"] = rounded(confidence, 1e-4);
  }
  if (full) frames_since_full_ = 0;
  first_ = false;
  return patch;
}

}  // namespace aura::perception
