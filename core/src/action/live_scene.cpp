// The world model's placed objects as collision volumes (live_scene.hpp).
#include "aura/action/live_scene.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <nlohmann/json.hpp>

#include "aura/json/diagnostic.hpp"
#include "aura/json/parse.hpp"
#include "aura/json/text_file.hpp"

namespace aura::action {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::optional<json> read_json(const fs::path& file) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) return std::nullopt;
  std::vector<Diagnostic> problems;
  const auto text = ::aura::json::read_text_file(file, problems);
  std::optional<json> doc;
  if (text) doc = ::aura::json::parse_text(*text, file.string(), problems);
  if (!problems.empty()) throw DiagnosticError(std::move(problems));
  return doc;
}

// A finite number in (0, hi], or a diagnostic.
std::optional<double> positive(const json& v, const std::string& file, const std::string& ptr, double hi,
                               std::vector<Diagnostic>& out) {
  if (v.is_number() && std::isfinite(v.get<double>()) && v.get<double>() > 0.0 && v.get<double>() <= hi)
    return v.get<double>();
  std::ostringstream bound;
  bound << hi;
  out.push_back(Diagnostic{file, ptr, 0, 0, "found " + describe_json(v) + ", expected a number in (0, " + bound.str() + "] (m)"});
  return std::nullopt;
}

template <int N>
std::optional<Eigen::Matrix<double, N, 1>> numbers(const json& v, const std::string& file, const std::string& ptr,
                                                   std::vector<Diagnostic>& out) {
  bool ok = v.is_array() && v.size() == N;
  Eigen::Matrix<double, N, 1> r;
  for (int i = 0; ok && i < N; ++i) {
    const json& x = v[static_cast<std::size_t>(i)];
    ok = x.is_number() && std::isfinite(x.get<double>()) && std::abs(x.get<double>()) < 100.0;
    if (ok) r[i] = x.get<double>();
  }
  if (ok) return r;
  out.push_back(Diagnostic{file, ptr, 0, 0, "found " + describe_json(v) + ", expected an array of " + std::to_string(N) + " numbers (m)"});
  return std::nullopt;
}

// collision_scene.json "objects".
void read_scene_objects(const json& objects, const std::string& file, LiveSceneSpec& spec, std::vector<Diagnostic>& out) {
  if (!objects.is_object()) {
    out.push_back(Diagnostic{file, "/objects", 0, 0, "found " + describe_json(objects) + ", expected an object {\"<object id>\": {...}}"});
    return;
  }
  for (auto it = objects.begin(); it != objects.end(); ++it) {
    const std::string ptr = "/objects/" + it.key();
    const json& e = *it;
    if (!e.is_object()) {
      out.push_back(Diagnostic{file, ptr, 0, 0, "found " + describe_json(e) + ", expected {\"size_m\": [x, y, z]} or {\"radius_m\", \"height_m\"}"});
      continue;
    }
    for (auto f = e.begin(); f != e.end(); ++f)
      if (f.key() != "size_m" && f.key() != "radius_m" && f.key() != "height_m" && f.key() != "places" && f.key() != "description")
        out.push_back(Diagnostic{file, ptr + "/" + f.key(), 0, 0, "unknown field \"" + f.key() + "\" (allowed: size_m, radius_m, height_m, places, description)"});
    LiveObjectShape shape;
    shape.source = "collision_scene.json";
    if (e.contains("size_m") == (e.contains("radius_m") || e.contains("height_m"))) {
      out.push_back(Diagnostic{file, ptr, 0, 0, "expected either \"size_m\": [x, y, z] (a box) or \"radius_m\" and \"height_m\" (a cylinder)"});
      continue;
    }
    if (e.contains("size_m")) {
      const auto s = numbers<3>(e["size_m"], file, ptr + "/size_m", out);
      if (!s || s->minCoeff() <= 0.0) {
        if (s) out.push_back(Diagnostic{file, ptr + "/size_m", 0, 0, "expected positive sides"});
        continue;
      }
      shape.size = *s;
    } else {
      const auto r = positive(e.value("radius_m", json()), file, ptr + "/radius_m", 2.0, out);
      const auto h = positive(e.value("height_m", json()), file, ptr + "/height_m", 3.0, out);
      if (!r || !h) continue;
      shape.cylinder = true;
      shape.size = Eigen::Vector3d(2 * *r, 2 * *r, *h);
    }
    if (e.contains("places")) {
      if (!e["places"].is_object()) {
        out.push_back(Diagnostic{file, ptr + "/places", 0, 0, "found " + describe_json(e["places"]) + ", expected {\"<region>\": [x, y, z]}"});
        continue;
      }
      for (auto p = e["places"].begin(); p != e["places"].end(); ++p)
        if (const auto v = numbers<3>(*p, file, ptr + "/places/" + p.key(), out)) shape.places[p.key()] = *v;
    }
    spec.objects[it.key()] = shape;
  }
}

// twin.json "objects" (footprint and slots) for the ids collision_scene.json does not describe.
void read_twin_objects(const json& twin, double height, bool sizes, LiveSceneSpec& spec) {
  if (!twin.is_object() || !twin.contains("objects") || !twin["objects"].is_object()) return;
  for (auto it = twin["objects"].begin(); it != twin["objects"].end(); ++it) {
    const json& o = *it;
    if (!o.is_object()) continue;
    const json size = o.value("size_m", json());
    const bool known = size.is_array() && size.size() == 2 && size[0].is_number() && size[1].is_number() &&
                       size[0].get<double>() > 0 && size[1].get<double>() > 0;
    std::map<std::string, Eigen::Vector2d> slots;
    if (o.contains("slots") && o["slots"].is_object())
      for (auto s = o["slots"].begin(); s != o["slots"].end(); ++s)
        if (s->is_array() && s->size() == 2 && (*s)[0].is_number() && (*s)[1].is_number())
          slots[s.key()] = Eigen::Vector2d((*s)[0].get<double>(), (*s)[1].get<double>());
    auto found = spec.objects.find(it.key());
    if (found != spec.objects.end()) {  // collision_scene.json's size wins; the twin's slots still place it
      for (const auto& [region, xy] : slots) found->second.slots.emplace(region, xy);
      continue;
    }
    if (!sizes) continue;
    LiveObjectShape shape;
    shape.source = "twin.json";
    shape.slots = std::move(slots);
    if (known) {
      shape.cylinder = o.value("shape", std::string("box")) == "circle";
      const double a = size[0].get<double>(), b = size[1].get<double>();
      shape.size = shape.cylinder ? Eigen::Vector3d(a, a, height) : Eigen::Vector3d(a, b, height);
    }
    spec.objects[it.key()] = std::move(shape);
  }
}

std::string fmt(double v) {
  std::ostringstream o;
  o.precision(3);
  o << std::fixed << v;
  return o.str();
}

}  // namespace

LiveSceneSpec load_live_scene_spec(const fs::path& task_dir, const CollisionScene& scene) {
  LiveSceneSpec spec;
  for (const SceneBox& b : scene.boxes)
    spec.surfaces[b.name] = Eigen::Vector3d(b.pose.translation().x(), b.pose.translation().y(),
                                            b.pose.translation().z() + 0.5 * b.size.z());
  std::vector<Diagnostic> out;
  const std::string file = (task_dir / "collision_scene.json").string();
  double height = kDefaultObjectHeight;
  bool from_twin = false;
  if (const auto doc = read_json(task_dir / "collision_scene.json"); doc && doc->is_object()) {
    if (doc->contains("live_objects")) {
      if ((*doc)["live_objects"].is_boolean()) spec.enabled = (*doc)["live_objects"].get<bool>();
      else out.push_back(Diagnostic{file, "/live_objects", 0, 0, "found " + describe_json((*doc)["live_objects"]) + ", expected true or false"});
    }
    if (doc->contains("live_objects_from_twin")) {
      if ((*doc)["live_objects_from_twin"].is_boolean()) from_twin = (*doc)["live_objects_from_twin"].get<bool>();
      else out.push_back(Diagnostic{file, "/live_objects_from_twin", 0, 0, "found " + describe_json((*doc)["live_objects_from_twin"]) + ", expected true or false"});
    }
    if (doc->contains("live_objects_height_m"))
      height = positive((*doc)["live_objects_height_m"], file, "/live_objects_height_m", 3.0, out).value_or(height);
    if (doc->contains("objects")) read_scene_objects((*doc)["objects"], file, spec, out);
  }
  if (!out.empty()) throw DiagnosticError(std::move(out));
  // The twin's slots place declared objects; its footprints size the others only on request.
  if (const auto twin = read_json(task_dir / "twin.json")) read_twin_objects(*twin, height, from_twin, spec);
  return spec;
}

LiveObjects place_world_objects(const LiveSceneSpec& spec, const json& world, const std::set<std::string>& skip,
                                const CollisionScene& scene) {
  LiveObjects live;
  if (!spec.enabled || !world.is_object() || !world.contains("objects") || !world["objects"].is_object()) return live;
  const std::vector<std::string> taken = scene.object_names();
  for (auto it = world["objects"].begin(); it != world["objects"].end(); ++it) {
    const std::string& id = it.key();
    if (!it->is_object() || !it->contains("location") || !(*it)["location"].is_string()) continue;
    const std::string region = (*it)["location"].get<std::string>();
    if (skip.count(id) || std::find(taken.begin(), taken.end(), id) != taken.end()) continue;
    if (region == "unknown" || region == "robot" || region == "human" || !world.value("agents", json::object()).value(region, json()).is_null())
      continue;  // held or not known to be anywhere
    const auto found = spec.objects.find(id);
    if (found == spec.objects.end()) {
      live.unsized.push_back(id);
      continue;
    }
    const LiveObjectShape& shape = found->second;
    std::optional<Eigen::Vector3d> base;
    const auto surface = spec.surfaces.find(region);
    if (const auto p = shape.places.find(region); p != shape.places.end()) base = p->second;
    else if (const auto s = shape.slots.find(region); s != shape.slots.end() && surface != spec.surfaces.end())
      base = Eigen::Vector3d(s->second.x(), s->second.y(), surface->second.z());
    else if (surface != spec.surfaces.end()) base = surface->second;
    if (!base) {
      live.notes.push_back(id + ": at \"" + region + "\", which no scene box or place of the object locates; left out");
      continue;
    }
    const Eigen::Vector3d centre = *base + Eigen::Vector3d(0.0, 0.0, 0.5 * shape.size.z());
    if (shape.cylinder) {
      SceneCylinder c;
      c.name = id;
      c.pose.translation() = centre;
      c.radius = 0.5 * shape.size.x();
      c.height = shape.size.z();
      live.cylinders.push_back(c);
    } else {
      SceneBox b;
      b.name = id;
      b.pose.translation() = centre;
      b.size = shape.size;
      live.boxes.push_back(b);
    }
  }
  return live;
}

std::string LiveObjects::describe() const {
  std::string s;
  const auto at = [](const Eigen::Isometry3d& p, double h) {
    const Eigen::Vector3d c = p.translation();
    return " at [" + fmt(c.x()) + ", " + fmt(c.y()) + ", " + fmt(c.z() - 0.5 * h) + "]";
  };
  for (const auto& b : boxes)
    s += (s.empty() ? "" : ", ") + b.name + " (box " + fmt(b.size.x()) + " x " + fmt(b.size.y()) + " x " + fmt(b.size.z()) + " m" + at(b.pose, b.size.z()) + ")";
  for (const auto& c : cylinders)
    s += (s.empty() ? "" : ", ") + c.name + " (cylinder r " + fmt(c.radius) + " h " + fmt(c.height) + " m" + at(c.pose, c.height) + ")";
  return s;
}

std::set<std::string> objects_of_skill(const json& definition, const json& parameters, const json& world) {
  std::set<std::string> out;
  if (!world.is_object() || !world.contains("objects") || !world["objects"].is_object()) return out;
  std::string text;
  if (definition.is_object())
    for (const char* key : {"effects", "preconditions"})
      if (definition.contains(key)) text += definition[key].dump();
  for (auto it = world["objects"].begin(); it != world["objects"].end(); ++it) {
    const std::string& id = it.key();
    if (text.find(id + ".") != std::string::npos) out.insert(id);
    if (parameters.is_object())
      for (const auto& [k, v] : parameters.items())
        if (v.is_string() && v.get<std::string>() == id) out.insert(id);
  }
  return out;
}

CollisionScene with_live_objects(CollisionScene scene, const LiveObjects& live) {
  scene.boxes.insert(scene.boxes.end(), live.boxes.begin(), live.boxes.end());
  scene.cylinders.insert(scene.cylinders.end(), live.cylinders.begin(), live.cylinders.end());
  return scene;
}

}  // namespace aura::action
