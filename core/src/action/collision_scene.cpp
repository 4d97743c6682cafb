#include "aura/action/collision_scene.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

#include <nlohmann/json.hpp>

#include "aura/json/parse.hpp"
#include "aura/json/text_file.hpp"

namespace aura::action {

namespace {

namespace fs = std::filesystem;

const std::set<std::string> kArmBodies{"base", "shoulder", "upper_arm", "forearm",
                                       "wrist_1", "wrist_2", "wrist_3", "tool"};

// Collects diagnostics about one file while reading its values.
class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  void add(const std::string& pointer, std::string message) {
    out.push_back(Diagnostic{file_, pointer, 0, 0, std::move(message)});
  }

  // A finite number in [lo, hi].
  std::optional<double> number(const nlohmann::json& v, const std::string& ptr, double lo, double hi) {
    if (!v.is_number()) {
      add(ptr, "found " + describe_json(v) + ", expected a number in [" + fmt(lo) + ", " + fmt(hi) + "]");
      return std::nullopt;
    }
    const double d = v.get<double>();
    if (!std::isfinite(d) || d < lo || d > hi) {
      add(ptr, "found " + fmt(d) + ", expected a number in [" + fmt(lo) + ", " + fmt(hi) + "]");
      return std::nullopt;
    }
    return d;
  }

  template <int N>
  std::optional<Eigen::Matrix<double, N, 1>> vector(const nlohmann::json& v, const std::string& ptr, double lo,
                                                    double hi) {
    if (!v.is_array() || v.size() != N) {
      add(ptr, "found " + describe_json(v) + ", expected an array of " + std::to_string(N) + " numbers");
      return std::nullopt;
    }
    Eigen::Matrix<double, N, 1> out_v;
    bool ok = true;
    for (int i = 0; i < N; ++i) {
      const auto x = number(v[static_cast<std::size_t>(i)], ptr + "/" + std::to_string(i), lo, hi);
      ok = ok && x;
      if (x) out_v[i] = *x;
    }
    if (!ok) return std::nullopt;
    return out_v;
  }

  // Reports members of `object` not in `allowed` (names starting "x-" are always allowed).
  void only(const nlohmann::json& object, const std::string& ptr, const std::set<std::string>& allowed) {
    for (auto it = object.begin(); it != object.end(); ++it) {
      if (allowed.count(it.key()) || it.key().rfind("x-", 0) == 0) continue;
      std::string names;
      for (const auto& a : allowed) names += (names.empty() ? "" : ", ") + a;
      add(ptr + "/" + it.key(), "unknown field \"" + it.key() + "\" (allowed: " + names + ", names matching \"^x-\")");
    }
  }

  bool is_object(const nlohmann::json& v, const std::string& ptr) {
    if (v.is_object()) return true;
    add(ptr, "found " + describe_json(v) + ", expected an object");
    return false;
  }

  std::vector<Diagnostic> out;

 private:
  static std::string fmt(double d) {
    std::string s = std::to_string(d);
    while (s.size() > 1 && s.back() == '0') s.pop_back();
    if (!s.empty() && s.back() == '.') s.pop_back();
    return s;
  }
  std::string file_;
};

constexpr double kFar = 100.0;  // m: no coordinate of a cell is further from the base
constexpr double kLarge = 20.0;

std::optional<std::string> object_name(Reader& r, const nlohmann::json& entry, const std::string& ptr,
                                       std::set<std::string>& names) {
  if (!entry.contains("name") || !entry["name"].is_string() || entry["name"].get<std::string>().empty()) {
    r.add(ptr + "/name", "expected a non-empty string naming the object");
    return std::nullopt;
  }
  const std::string name = entry["name"].get<std::string>();
  if (kArmBodies.count(name)) r.add(ptr + "/name", "\"" + name + "\" names an arm body; expected another name");
  if (!names.insert(name).second) r.add(ptr + "/name", "duplicate object name \"" + name + "\"");
  return name;
}

void read_boxes(Reader& r, const nlohmann::json& list, CollisionScene& scene, std::set<std::string>& names) {
  if (!list.is_array()) return r.add("/boxes", "found " + describe_json(list) + ", expected an array of boxes");
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string ptr = "/boxes/" + std::to_string(i);
    if (!r.is_object(list[i], ptr)) continue;
    r.only(list[i], ptr, {"name", "center_m", "size_m", "yaw_rad", "description"});
    SceneBox b;
    const auto name = object_name(r, list[i], ptr, names);
    const auto c = r.vector<3>(list[i].value("center_m", nlohmann::json()), ptr + "/center_m", -kFar, kFar);
    const auto s = r.vector<3>(list[i].value("size_m", nlohmann::json()), ptr + "/size_m", 1e-4, kFar);
    double yaw = 0.0;
    if (list[i].contains("yaw_rad")) yaw = r.number(list[i]["yaw_rad"], ptr + "/yaw_rad", -10.0, 10.0).value_or(0.0);
    if (!name || !c || !s) continue;
    b.name = *name;
    b.pose.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    b.pose.translation() = *c;
    b.size = *s;
    scene.boxes.push_back(b);
  }
}

void read_cylinders(Reader& r, const nlohmann::json& list, CollisionScene& scene, std::set<std::string>& names) {
  if (!list.is_array())
    return r.add("/cylinders", "found " + describe_json(list) + ", expected an array of cylinders");
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string ptr = "/cylinders/" + std::to_string(i);
    if (!r.is_object(list[i], ptr)) continue;
    r.only(list[i], ptr, {"name", "center_m", "radius_m", "height_m", "description"});
    const auto name = object_name(r, list[i], ptr, names);
    const auto c = r.vector<3>(list[i].value("center_m", nlohmann::json()), ptr + "/center_m", -kFar, kFar);
    const auto rad = r.number(list[i].value("radius_m", nlohmann::json()), ptr + "/radius_m", 1e-4, kFar);
    const auto h = r.number(list[i].value("height_m", nlohmann::json()), ptr + "/height_m", 1e-4, kFar);
    if (!name || !c || !rad || !h) continue;
    SceneCylinder cyl;
    cyl.name = *name;
    cyl.pose.translation() = *c;
    cyl.radius = *rad;
    cyl.height = *h;
    scene.cylinders.push_back(cyl);
  }
}

void read_planes(Reader& r, const nlohmann::json& list, CollisionScene& scene, std::set<std::string>& names) {
  if (!list.is_array()) return r.add("/planes", "found " + describe_json(list) + ", expected an array of planes");
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string ptr = "/planes/" + std::to_string(i);
    if (!r.is_object(list[i], ptr)) continue;
    r.only(list[i], ptr, {"name", "normal", "offset_m", "description"});
    const auto name = object_name(r, list[i], ptr, names);
    const auto n = r.vector<3>(list[i].value("normal", nlohmann::json()), ptr + "/normal", -1.0, 1.0);
    const auto d = r.number(list[i].value("offset_m", nlohmann::json()), ptr + "/offset_m", -kFar, kFar);
    if (n && n->norm() < 0.5) r.add(ptr + "/normal", "expected a unit normal (length 1), found length " + std::to_string(n->norm()));
    if (!name || !n || !d || n->norm() < 0.5) continue;
    scene.planes.push_back(ScenePlane{*name, n->normalized(), *d});
  }
}

void read_tool_and_held(Reader& r, const nlohmann::json& doc, TaskCollisionScene& out) {
  if (doc.contains("tool") && r.is_object(doc["tool"], "/tool")) {
    r.only(doc["tool"], "/tool", {"length_m", "radius_m"});
    if (doc["tool"].contains("length_m"))
      out.scene.tool.length = r.number(doc["tool"]["length_m"], "/tool/length_m", 0.0, 1.0).value_or(out.scene.tool.length);
    if (doc["tool"].contains("radius_m"))
      out.scene.tool.radius = r.number(doc["tool"]["radius_m"], "/tool/radius_m", 0.001, 0.5).value_or(out.scene.tool.radius);
  }
  if (doc.contains("held_object") && r.is_object(doc["held_object"], "/held_object")) {
    const auto& h = doc["held_object"];
    r.only(h, "/held_object", {"name", "size_m", "offset_m"});
    if (h.contains("name")) {
      if (h["name"].is_string() && !h["name"].get<std::string>().empty())
        out.held_when_closed.name = h["name"].get<std::string>();
      else
        r.add("/held_object/name", "found " + describe_json(h["name"]) + ", expected a non-empty string");
    }
    if (h.contains("size_m"))
      if (auto s = r.vector<3>(h["size_m"], "/held_object/size_m", 1e-4, 2.0)) out.held_when_closed.size = *s;
    if (h.contains("offset_m"))
      if (auto o = r.vector<3>(h["offset_m"], "/held_object/offset_m", -2.0, 2.0)) out.held_when_closed.offset = *o;
  }
}

void read_allowed(Reader& r, const nlohmann::json& list, const std::set<std::string>& names, TaskCollisionScene& out) {
  if (!list.is_array()) return r.add("/allowed", "found " + describe_json(list) + ", expected an array of [body, body] pairs");
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string ptr = "/allowed/" + std::to_string(i);
    const auto& p = list[i];
    if (!p.is_array() || p.size() != 2 || !p[0].is_string() || !p[1].is_string()) {
      r.add(ptr, "found " + describe_json(p) + ", expected [body, body]: two names of arm bodies, the held object or scene objects");
      continue;
    }
    for (std::size_t k = 0; k < 2; ++k) {
      const std::string n = p[k].get<std::string>();
      if (!kArmBodies.count(n) && !names.count(n) && n != out.held_when_closed.name)
        r.add(ptr + "/" + std::to_string(k), "unknown body \"" + n + "\", expected an arm body (base shoulder upper_arm forearm wrist_1 wrist_2 wrist_3 tool), the held object or a scene object");
    }
    out.scene.allowed.emplace_back(p[0].get<std::string>(), p[1].get<std::string>());
  }
}

}  // namespace

std::vector<SceneBox> support_slabs(const std::vector<SupportRegion>& regions, const NamedPositions& positions,
                                    const ToolVolume& tool, const DeriveOptions& options) {
  // The fingertip of every named position: the flange plus the tool along its z axis.
  std::vector<Eigen::Vector3d> tips;
  for (const auto& [name, p] : positions.entries()) {
    if (!p.joints && !p.pose) continue;
    const Eigen::Isometry3d flange = p.joints ? ur5::forward(*p.joints) : to_isometry(*p.pose);
    tips.push_back(flange * Eigen::Vector3d(0.0, 0.0, tool.length));
  }
  std::vector<std::optional<double>> surface(regions.size());
  double lowest = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < regions.size(); ++i) {
    const Eigen::Vector2d half = 0.5 * regions[i].size + Eigen::Vector2d::Constant(options.position_margin);
    for (const Eigen::Vector3d& tip : tips) {
      const Eigen::Vector2d d = (tip.head<2>() - regions[i].center).cwiseAbs();
      if (d.x() > half.x() || d.y() > half.y()) continue;
      const double top = tip.z() - options.surface_gap;
      surface[i] = surface[i] ? std::min(*surface[i], top) : top;
    }
    if (surface[i]) lowest = std::min(lowest, *surface[i]);
  }
  std::vector<SceneBox> out;
  if (!std::isfinite(lowest)) return out;  // no position above any region: nothing known
  for (std::size_t i = 0; i < regions.size(); ++i) {
    SceneBox b;
    b.name = regions[i].name;
    const double top = surface[i].value_or(lowest);
    b.pose.translation() = Eigen::Vector3d(regions[i].center.x(), regions[i].center.y(), top - 0.5 * options.slab_thickness);
    b.size = Eigen::Vector3d(regions[i].size.x(), regions[i].size.y(), options.slab_thickness);
    out.push_back(b);
  }
  // The floor: the lowest surface, but never above the base's mounting plane (z = 0), as a
  // box far wider than the reach (named "floor").
  SceneBox floor;
  floor.name = "floor";
  floor.pose.translation() = Eigen::Vector3d(0.0, 0.0, std::min(lowest, 0.0) - 0.5 * kLarge * 0.1);
  floor.size = Eigen::Vector3d(kLarge, kLarge, kLarge * 0.1);
  out.push_back(floor);
  return out;
}

std::optional<std::vector<SupportRegion>> twin_regions(const fs::path& task_dir) {
  const fs::path file = task_dir / "twin.json";
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) return std::nullopt;
  std::vector<Diagnostic> problems;
  const auto text = json::read_text_file(file, problems);
  std::optional<nlohmann::json> doc;
  if (text) doc = json::parse_text(*text, file.string(), problems);
  if (!problems.empty()) throw DiagnosticError(std::move(problems));
  Reader r(file.string());
  std::vector<SupportRegion> out;
  const nlohmann::json regions = doc->is_object() ? doc->value("regions", nlohmann::json::object()) : nlohmann::json();
  if (!regions.is_object()) {
    r.add("/regions", "found " + describe_json(regions) + ", expected an object of regions");
    throw DiagnosticError(std::move(r.out));
  }
  for (auto it = regions.begin(); it != regions.end(); ++it) {
    const std::string ptr = "/regions/" + it.key();
    if (!r.is_object(*it, ptr)) continue;
    const auto c = r.vector<2>(it->value("center_m", nlohmann::json()), ptr + "/center_m", -kFar, kFar);
    const auto s = r.vector<2>(it->value("size_m", nlohmann::json()), ptr + "/size_m", 1e-4, kFar);
    if (c && s) out.push_back(SupportRegion{it.key(), *c, *s});
  }
  if (!r.out.empty()) throw DiagnosticError(std::move(r.out));
  return out;
}

TaskCollisionScene collision_scene_from_json(const nlohmann::json& doc, const std::string& file,
                                             const std::optional<std::vector<SupportRegion>>& regions,
                                             const NamedPositions& positions) {
  Reader r(file);
  TaskCollisionScene out;
  out.source = fs::path(file).filename().string();
  if (!doc.is_object()) {
    r.add("", "found " + describe_json(doc) + ", expected an object");
    throw DiagnosticError(std::move(r.out));
  }
  r.only(doc, "", {"description", "from_twin", "derive", "boxes", "cylinders", "planes", "tool", "held_object",
                   "allowed", "margin_m", "resolution_m", "objects", "live_objects",
                   "live_objects_from_twin", "live_objects_height_m"});
  std::set<std::string> names;
  read_tool_and_held(r, doc, out);
  if (doc.contains("boxes")) read_boxes(r, doc["boxes"], out.scene, names);
  if (doc.contains("cylinders")) read_cylinders(r, doc["cylinders"], out.scene, names);
  if (doc.contains("planes")) read_planes(r, doc["planes"], out.scene, names);
  if (doc.contains("margin_m")) out.options.margin = r.number(doc["margin_m"], "/margin_m", 0.0, 0.2).value_or(0.0);
  if (doc.contains("resolution_m"))
    out.options.resolution = r.number(doc["resolution_m"], "/resolution_m", 0.001, 0.1).value_or(0.01);
  bool from_twin = true;
  if (doc.contains("from_twin")) {
    if (doc["from_twin"].is_boolean())
      from_twin = doc["from_twin"].get<bool>();
    else
      r.add("/from_twin", "found " + describe_json(doc["from_twin"]) + ", expected true or false");
  }
  DeriveOptions derive;
  if (doc.contains("derive") && r.is_object(doc["derive"], "/derive")) {
    r.only(doc["derive"], "/derive", {"surface_gap_m", "slab_thickness_m"});
    if (doc["derive"].contains("surface_gap_m"))
      derive.surface_gap = r.number(doc["derive"]["surface_gap_m"], "/derive/surface_gap_m", 0.0, 0.5).value_or(derive.surface_gap);
    if (doc["derive"].contains("slab_thickness_m"))
      derive.slab_thickness =
          r.number(doc["derive"]["slab_thickness_m"], "/derive/slab_thickness_m", 0.001, 1.0).value_or(derive.slab_thickness);
  }
  if (from_twin && regions) {
    for (SceneBox& b : support_slabs(*regions, positions, out.scene.tool, derive)) {
      if (names.count(b.name)) continue;  // the file's own object of that name wins
      names.insert(b.name);
      out.scene.boxes.push_back(std::move(b));
    }
    out.source += " + twin.json regions";
  }
  if (doc.contains("allowed")) read_allowed(r, doc["allowed"], names, out);
  if (!r.out.empty()) throw DiagnosticError(std::move(r.out));
  return out;
}

std::optional<TaskCollisionScene> load_task_collision_scene(const fs::path& task_dir, const NamedPositions& positions) {
  const auto regions = twin_regions(task_dir);
  const fs::path file = task_dir / "collision_scene.json";
  std::error_code ec;
  if (fs::is_regular_file(file, ec)) {
    std::vector<Diagnostic> problems;
    const auto text = json::read_text_file(file, problems);
    std::optional<nlohmann::json> doc;
    if (text) doc = json::parse_text(*text, file.string(), problems);
    if (!problems.empty()) throw DiagnosticError(std::move(problems));
    return collision_scene_from_json(*doc, file.string(), regions, positions);
  }
  if (!regions) return std::nullopt;
  TaskCollisionScene out;
  out.scene.boxes = support_slabs(*regions, positions, out.scene.tool);
  out.source = "twin.json regions";
  return out;
}

}  // namespace aura::action
