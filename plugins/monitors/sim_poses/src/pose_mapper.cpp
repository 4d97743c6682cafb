#include "aura/sim_poses/pose_mapper.hpp"

#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>

namespace aura::sim_poses {

bool RegionBox::contains(double x, double y) const {
  return std::abs(x - center_x) <= size_x / 2 && std::abs(y - center_y) <= size_y / 2;
}

namespace {

std::set<std::string> ids_of(const nlohmann::json& task, const char* list) {
  std::set<std::string> ids;
  const auto scene = task.find("scene");
  if (scene == task.end() || !scene->is_object()) return ids;
  const auto entries = scene->find(list);
  if (entries == scene->end() || !entries->is_array()) return ids;
  for (const auto& entry : *entries)
    if (entry.is_object() && entry.contains("id") && entry["id"].is_string()) ids.insert(entry["id"].get<std::string>());
  return ids;
}

std::string join(const std::vector<std::string>& lines) {
  std::string out;
  for (const auto& line : lines) out += (out.empty() ? "" : "; ") + line;
  return out;
}

}  // namespace

Config parse_config(const nlohmann::json& config, const nlohmann::json& task) {
  Config out;
  std::vector<std::string> problems;
  const std::set<std::string> objects = ids_of(task, "objects");
  const std::set<std::string> regions = ids_of(task, "regions");
  for (std::size_t i = 0; i < config.at("objects").size(); ++i) {
    const std::string id = config["objects"][i].get<std::string>();
    if (!objects.contains(id))
      problems.push_back("/objects/" + std::to_string(i) + ": \"" + id + "\" is not an object of initial_scene.json");
    out.objects.push_back(id);
  }
  for (const auto& [id, box] : config.at("regions").items()) {
    if (!regions.contains(id)) problems.push_back("/regions/" + id + ": not a region of initial_scene.json");
    out.regions.push_back({id, box["center_m"][0].get<double>(), box["center_m"][1].get<double>(),
                           box["size_m"][0].get<double>(), box["size_m"][1].get<double>()});
  }
  if (out.regions.empty()) problems.push_back("/regions: empty, expected at least one region box");
  out.stacking = config.value("stacking", false);
  out.stack_xy_tolerance_m = config.value("stack_xy_tolerance_m", out.stack_xy_tolerance_m);
  out.stack_min_dz_m = config.value("stack_min_dz_m", out.stack_min_dz_m);
  out.listen = config.value("listen", std::string());
  if (!problems.empty()) throw std::invalid_argument("sim_poses config: " + join(problems));
  return out;
}

PoseMapper::PoseMapper(Config config) : config_(std::move(config)) {}

namespace {

struct Position {
  double x, y, z;
};

Position position_of(const nlohmann::json& pose, const std::string& at) {
  if (!pose.is_object() || !pose.contains("position"))
    throw std::invalid_argument(at + ": expected an object with \"position\": [x, y, z]");
  const auto& p = pose["position"];
  if (!p.is_array() || p.size() != 3)
    throw std::invalid_argument(at + "/position: found " + p.dump() + ", expected [x, y, z] in metres");
  Position out{};
  double* fields[3] = {&out.x, &out.y, &out.z};
  for (std::size_t i = 0; i < 3; ++i) {
    if (!p[i].is_number() || !std::isfinite(p[i].get<double>()))
      throw std::invalid_argument(at + "/position/" + std::to_string(i) + ": found " + p[i].dump() +
                                  ", expected a finite number of metres");
    *fields[i] = p[i].get<double>();
  }
  return out;
}

}  // namespace

std::optional<nlohmann::json> PoseMapper::update(const nlohmann::json& message) {
  if (!message.is_object()) throw std::invalid_argument("pose message: expected a JSON object");
  const auto poses = message.find("poses");
  if (poses == message.end() || !poses->is_object())
    throw std::invalid_argument("pose message: /poses: missing or not an object of {id: {\"position\": [x, y, z]}}");

  std::map<std::string, Position> seen;  // validate everything before changing anything
  for (const auto& id : config_.objects)
    if (const auto pose = poses->find(id); pose != poses->end()) seen.emplace(id, position_of(*pose, "/poses/" + id));

  nlohmann::json objects = nlohmann::json::object();
  for (const auto& [id, p] : seen) {
    const RegionBox* best = nullptr;
    for (const auto& region : config_.regions)
      if (region.contains(p.x, p.y) && (!best || region.area() < best->area())) best = &region;
    if (best && location_[id] != best->id) {
      location_[id] = best->id;
      objects[id]["location"] = best->id;
    }
    if (!config_.stacking) continue;
    std::string below = "none";
    double best_dz = std::numeric_limits<double>::infinity();
    for (const auto& [other, q] : seen) {
      if (other == id) continue;
      const double dz = p.z - q.z;
      if (std::hypot(p.x - q.x, p.y - q.y) <= config_.stack_xy_tolerance_m && dz >= config_.stack_min_dz_m &&
          dz < best_dz) {
        best_dz = dz;
        below = other;
      }
    }
    if (on_top_of_[id] != below) {
      on_top_of_[id] = below;
      objects[id]["on_top_of"] = below;
    }
  }
  if (objects.empty()) return std::nullopt;
  nlohmann::json patch = {{"objects", std::move(objects)}};
  if (message.contains("t") && message["t"].is_number()) patch["t"] = message["t"];
  return patch;
}

}  // namespace aura::sim_poses
