#include "auraplug/perception/config.hpp"

#include <set>

#include "aura/json/schema.hpp"
#include "auraplug/perception/config_schema.hpp"

namespace aura::perception {

namespace {

std::string escape(const std::string& token) {
  std::string out;
  for (char c : token) {
    if (c == '~') out += "~0";
    else if (c == '/') out += "~1";
    else out += c;
  }
  return out;
}

class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  void problem(std::string pointer, std::string message) {
    diagnostics_.push_back(Diagnostic{source_, std::move(pointer), 0, 0, std::move(message)});
  }
  void finish() {
    if (!diagnostics_.empty()) throw DiagnosticError(std::move(diagnostics_));
  }

 private:
  std::string source_;
  std::vector<Diagnostic> diagnostics_;
};

const json::Schema& compiled_schema() {
  static const json::Schema schema = json::Schema::compile(nlohmann::json::parse(kConfigSchema));
  return schema;
}

HsvRange read_range(const nlohmann::json& j) {
  HsvRange r;
  for (int i = 0; i < 3; ++i) {
    r.lo[i] = j.at("lo").at(i).get<int>();
    r.hi[i] = j.at("hi").at(i).get<int>();
  }
  return r;
}

std::map<std::string, std::vector<std::string>> read_label_ids(const nlohmann::json& j) {
  std::map<std::string, std::vector<std::string>> out;
  for (const auto& [label, ids] : j.items()) out[label] = ids.get<std::vector<std::string>>();
  return out;
}

// Labels the backend can produce, for the "regions"/"objects" cross-check.
std::set<std::string> backend_labels(const PerceptionConfig& c) {
  std::set<std::string> labels;
  switch (c.backend) {
    case Backend::color:
      for (const auto& [label, _] : c.color.labels) labels.insert(label);
      break;
    case Backend::aruco:
      for (const auto& [_, marker] : c.aruco.markers) labels.insert(marker.label);
      break;
    case Backend::http:
      labels.insert(c.http.prompts.begin(), c.http.prompts.end());
      break;
  }
  return labels;
}

void check_labels_and_ids(const PerceptionConfig& c, Reader& reader) {
  const std::set<std::string> produced = backend_labels(c);
  std::map<std::string, std::string> id_owner;  // id -> pointer of its first use
  for (const char* section : {"regions", "objects"}) {
    const auto& map = std::string(section) == "regions" ? c.regions : c.objects;
    for (const auto& [label, ids] : map) {
      const std::string at = std::string("/") + section + "/" + escape(label);
      if (!produced.count(label))
        reader.problem(at, std::string("found label \"") + label + "\", expected a label the " +
                               to_string(c.backend) + " backend produces");
      if (std::string(section) == "objects" && c.regions.count(label))
        reader.problem(at, "found label \"" + label + "\" both in /regions and /objects, expected one role per label");
      for (std::size_t i = 0; i < ids.size(); ++i) {
        const std::string id_at = at + "/" + std::to_string(i);
        auto [it, inserted] = id_owner.emplace(ids[i], id_at);
        if (!inserted)
          reader.problem(id_at, "found id \"" + ids[i] + "\" again (first at " + it->second +
                                    "), expected every region and object id once");
      }
    }
  }
  if (c.storage_region && c.region_label_of(*c.storage_region).empty())
    reader.problem("/storage_region", "found \"" + *c.storage_region + "\", expected one of the ids under /regions");
}

}  // namespace

const char* to_string(Backend backend) {
  switch (backend) {
    case Backend::color: return "color";
    case Backend::aruco: return "aruco";
    case Backend::http: return "http";
  }
  return "?";
}

std::string PerceptionConfig::region_label_of(const std::string& id) const {
  for (const auto& [label, ids] : regions)
    for (const auto& candidate : ids)
      if (candidate == id) return label;
  return {};
}

std::string PerceptionConfig::object_label_of(const std::string& id) const {
  for (const auto& [label, ids] : objects)
    for (const auto& candidate : ids)
      if (candidate == id) return label;
  return {};
}

namespace {

ColorSettings read_color(const nlohmann::json& cj, Reader& reader) {
  ColorSettings color;
  for (const auto& [label, lj] : cj["labels"].items()) {
    ColorLabel l;
    for (const auto& rj : lj["ranges"]) l.ranges.push_back(read_range(rj));
    l.min_area_px = lj.value("min_area_px", l.min_area_px);
    color.labels[label] = std::move(l);
  }
  color.morph_kernel_px = cj.value("morph_kernel_px", color.morph_kernel_px);
  for (const auto& [label, l] : color.labels)
    for (std::size_t i = 0; i < l.ranges.size(); ++i)
      for (int k = 0; k < 3; ++k)
        if (l.ranges[i].lo[k] > l.ranges[i].hi[k])
          reader.problem("/color/labels/" + escape(label) + "/ranges/" + std::to_string(i) + "/lo/" + std::to_string(k),
                         "found " + std::to_string(l.ranges[i].lo[k]) + " above hi " +
                             std::to_string(l.ranges[i].hi[k]) + ", expected lo <= hi (split a wrapping hue into two ranges)");
  return color;
}

ArucoSettings read_aruco(const nlohmann::json& aj, Reader& reader) {
  ArucoSettings aruco;
  aruco.dictionary = aj.value("dictionary", aruco.dictionary);
  for (const auto& [id, mj] : aj["markers"].items())
    aruco.markers[std::stoi(id)] = ArucoMarker{mj["label"].get<std::string>(), mj.value("scale", 1.0)};
  if (aj.contains("marker_length_m")) aruco.marker_length_m = aj["marker_length_m"].get<double>();
  if (aj.contains("camera")) {
    const auto& kj = aj["camera"];
    aruco.camera = CameraIntrinsics{kj["fx"].get<double>(), kj["fy"].get<double>(), kj["cx"].get<double>(),
                                    kj["cy"].get<double>(), kj.value("distortion", std::vector<double>{})};
  }
  if (aruco.camera.has_value() != aruco.marker_length_m.has_value())
    reader.problem(aruco.camera ? "/aruco/marker_length_m" : "/aruco/camera",
                   "missing, expected both /aruco/camera and /aruco/marker_length_m for a pose (or neither)");
  return aruco;
}

// The prompts default to every region label, then every object label.
HttpSettings read_http(const nlohmann::json& hj, const PerceptionConfig& c) {
  HttpSettings http;
  http.url = hj["url"].get<std::string>();
  if (hj.contains("prompts")) {
    http.prompts = hj["prompts"].get<std::vector<std::string>>();
  } else {
    for (const auto& [label, _] : c.regions) http.prompts.push_back(label);
    for (const auto& [label, _] : c.objects) http.prompts.push_back(label);
  }
  http.timeout_s = hj.value("timeout_s", http.timeout_s);
  http.jpeg_quality = hj.value("jpeg_quality", http.jpeg_quality);
  http.min_score = hj.value("min_score", http.min_score);
  return http;
}

}  // namespace

PerceptionConfig parse_config(const nlohmann::json& j, const std::string& source) {
  Reader reader(source);
  for (const auto& error : compiled_schema().validate(j)) reader.problem(error.pointer, error.message);
  reader.finish();

  PerceptionConfig c;
  const std::string backend = j.at("backend").get<std::string>();
  c.backend = backend == "color" ? Backend::color : backend == "aruco" ? Backend::aruco : Backend::http;
  if (!j.contains(backend))
    reader.problem("/" + backend, "missing, expected the settings of the \"" + backend + "\" backend");
  reader.finish();

  if (j.contains("color")) c.color = read_color(j["color"], reader);
  if (j.contains("aruco")) c.aruco = read_aruco(j["aruco"], reader);
  c.regions = read_label_ids(j["regions"]);
  c.objects = read_label_ids(j["objects"]);
  if (j.contains("http")) c.http = read_http(j["http"], c);
  if (j.contains("storage_region")) c.storage_region = j["storage_region"].get<std::string>();
  c.min_overlap = j.value("min_overlap", c.min_overlap);
  c.proximity_max_px = j.value("proximity_max_px", c.proximity_max_px);
  if (j.contains("identity_max_jump_px")) c.identity_max_jump_px = j["identity_max_jump_px"].get<double>();
  c.region_fill = j.value("region_fill", std::string("convex_hull")) == "holes" ? RegionFill::holes : RegionFill::convex_hull;
  c.region_occlusion_ratio = j.value("region_occlusion_ratio", c.region_occlusion_ratio);
  if (j.contains("occlusion_timeout_s")) c.occlusion_timeout_s = j["occlusion_timeout_s"].get<double>();
  c.full_refresh_frames = j.value("full_refresh_frames", c.full_refresh_frames);
  if (j.contains("overlay")) {
    const auto& oj = j["overlay"];
    c.overlay = OverlaySettings{oj["dir"].get<std::string>(), oj.value("every_n_frames", 10)};
  }
  if (j.contains("schedule")) {
    const auto& sj = j["schedule"];
    if (sj.contains("every_n_frames")) c.schedule.every_n_frames = sj["every_n_frames"].get<int>();
    if (sj.contains("every_s")) c.schedule.every_s = sj["every_s"].get<double>();
    if (sj.contains("slow")) c.schedule.slow = sj["slow"].get<bool>();
    if (c.schedule.every_n_frames && c.schedule.every_s)
      reader.problem("/schedule", "found both every_n_frames and every_s, expected one of them");
  }
  for (const char* section : {"regions", "objects"})
    if (j[section].empty()) reader.problem(std::string("/") + section, "found an empty object, expected label -> ids");
  if (c.backend == Backend::color && c.color.labels.empty())
    reader.problem("/color/labels", "found an empty object, expected label -> HSV ranges");
  if (c.backend == Backend::aruco && c.aruco.markers.empty())
    reader.problem("/aruco/markers", "found an empty object, expected marker id -> label");
  check_labels_and_ids(c, reader);
  reader.finish();
  return c;
}

std::vector<Diagnostic> check_against_scene(const PerceptionConfig& config, const nlohmann::json& scene,
                                            const std::string& source) {
  std::set<std::string> region_ids, object_ids;
  if (scene.is_object()) {
    for (const char* key : {"regions", "objects"}) {
      if (!scene.contains(key) || !scene[key].is_array()) continue;
      for (const auto& entry : scene[key])
        if (entry.is_object() && entry.contains("id") && entry["id"].is_string())
          (std::string(key) == "regions" ? region_ids : object_ids).insert(entry["id"].get<std::string>());
    }
  }
  std::vector<Diagnostic> out;
  auto check = [&](const char* section, const std::map<std::string, std::vector<std::string>>& map,
                   const std::set<std::string>& known, const char* what) {
    for (const auto& [label, ids] : map)
      for (std::size_t i = 0; i < ids.size(); ++i)
        if (!known.count(ids[i]))
          out.push_back(Diagnostic{source, std::string("/") + section + "/" + escape(label) + "/" + std::to_string(i), 0, 0,
                                   "found \"" + ids[i] + "\", expected " + what + " of initial_scene.json"});
  };
  check("regions", config.regions, region_ids, "a region id");
  check("objects", config.objects, object_ids, "an object id");
  return out;
}

}  // namespace aura::perception
