// auraplug/perception/config.hpp -- the perception monitor's configuration.
//
// The task profile gives the monitor a JSON object (docs/perception.md lists every field);
// kConfigSchema is its JSON Schema, published by the plugin so the host validates it before
// create (auraplug/perception/config_schema.hpp). parse_config() validates again with the same schema (so the library can be used
// without a host), then checks what a schema cannot say (an id used twice, a storage
// region that is not a region, the settings of the chosen backend present) and throws
// aura::DiagnosticError naming the JSON pointer of every problem. check_against_scene()
// checks that every region and object id exists in the task's initial_scene.json.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "aura/json/diagnostic.hpp"

namespace aura::perception {

enum class Backend { color, aruco, http };

// How a region mask is completed before assignment: its convex hull (tables, shelves: fills
// holes and the notches objects and arms cut into it) or only its holes (non-convex areas).
enum class RegionFill { convex_hull, holes };

struct HsvRange {
  int lo[3] = {0, 0, 0};    // H 0..179, S 0..255, V 0..255 (OpenCV units)
  int hi[3] = {179, 255, 255};
};

struct ColorLabel {
  std::vector<HsvRange> ranges;  // union; two ranges express a hue wrapping past 179
  int min_area_px = 200;
};

struct ColorSettings {
  std::map<std::string, ColorLabel> labels;
  int morph_kernel_px = 5;  // opening then closing with a square kernel; 0 or 1 = none
};

struct ArucoMarker {
  std::string label;
  double scale = 1.0;  // the mask is the marker quad scaled about its centre
};

struct CameraIntrinsics {
  double fx = 0, fy = 0, cx = 0, cy = 0;
  std::vector<double> distortion;  // OpenCV order (k1 k2 p1 p2 [k3 ...]); empty = none
};

struct ArucoSettings {
  std::string dictionary = "DICT_4X4_50";
  std::map<int, ArucoMarker> markers;  // unmapped marker ids are ignored
  std::optional<double> marker_length_m;
  std::optional<CameraIntrinsics> camera;  // pose only with both length and camera
};

struct HttpSettings {
  std::string url;
  std::vector<std::string> prompts;  // default: every configured region and object label
  double timeout_s = 10.0;
  int jpeg_quality = 90;
  double min_score = 0.0;
};

struct OverlaySettings {
  std::string dir;          // written as perception_<sequence>.png
  int every_n_frames = 10;
};

struct ScheduleSettings {
  std::optional<int> every_n_frames;
  std::optional<double> every_s;
  std::optional<bool> slow;
};

struct PerceptionConfig {
  Backend backend = Backend::color;
  ColorSettings color;
  ArucoSettings aruco;
  HttpSettings http;

  std::map<std::string, std::vector<std::string>> regions;  // label -> region ids
  std::map<std::string, std::vector<std::string>> objects;  // label -> object ids
  std::optional<std::string> storage_region;

  double min_overlap = 0.5;          // ρ at or above: the "overlap" rule decides
  double proximity_max_px = 80.0;    // "proximity" rule only within this distance
  std::optional<double> identity_max_jump_px;  // gate for identity continuity
  RegionFill region_fill = RegionFill::convex_hull;
  double region_occlusion_ratio = 0.6;  // a region seen smaller than this keeps its mask
  std::optional<double> occlusion_timeout_s;
  int full_refresh_frames = 30;      // 0 = only changes after the first patch
  std::optional<OverlaySettings> overlay;
  ScheduleSettings schedule;

  // Label of a region id / object id, or empty.
  std::string region_label_of(const std::string& id) const;
  std::string object_label_of(const std::string& id) const;
};

// Throws aura::DiagnosticError (file = `source`, pointers into `config`).
PerceptionConfig parse_config(const nlohmann::json& config, const std::string& source = "perception config");

// Every configured region / object id missing from the scene (initial_scene.json content),
// as diagnostics on `source`; empty when all are present.
std::vector<Diagnostic> check_against_scene(const PerceptionConfig& config, const nlohmann::json& scene,
                                            const std::string& source = "perception config");

const char* to_string(Backend backend);

}  // namespace aura::perception
