#include "auraplug/sim_poses/pose_mapper.hpp"

#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>
#include <tuple>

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

const char* to_string(AttributeType type) {
  switch (type) {
    case AttributeType::string: return "string";
    case AttributeType::boolean: return "boolean";
    case AttributeType::integer: return "integer";
    case AttributeType::number: return "number";
  }
  return "?";
}

// object -> attribute -> type, from each scene object's initial "attributes".
std::map<std::string, std::map<std::string, AttributeType>> declared_attributes(const nlohmann::json& task) {
  std::map<std::string, std::map<std::string, AttributeType>> out;
  const auto scene = task.find("scene");
  if (scene == task.end() || !scene->is_object() || !scene->contains("objects") || !(*scene)["objects"].is_array()) return out;
  for (const auto& entry : (*scene)["objects"]) {
    if (!entry.is_object() || !entry.contains("id") || !entry["id"].is_string()) continue;
    auto& attributes = out[entry["id"].get<std::string>()];
    const auto declared = entry.find("attributes");
    if (declared == entry.end() || !declared->is_object()) continue;
    for (const auto& [name, value] : declared->items()) {
      if (value.is_boolean()) attributes[name] = AttributeType::boolean;
      else if (value.is_number_integer()) attributes[name] = AttributeType::integer;
      else if (value.is_number()) attributes[name] = AttributeType::number;
      else if (value.is_string()) attributes[name] = AttributeType::string;
    }
  }
  return out;
}

bool has_type(const nlohmann::json& value, AttributeType type) {
  switch (type) {
    case AttributeType::string: return value.is_string();
    case AttributeType::boolean: return value.is_boolean();
    case AttributeType::integer: return value.is_number_integer();
    case AttributeType::number: return value.is_number() && std::isfinite(value.get<double>());
  }
  return false;
}

std::string names_of(const std::map<std::string, AttributeType>& attributes) {
  std::string out;
  for (const auto& [name, type] : attributes) out += (out.empty() ? "" : ", ") + name;
  return out.empty() ? "it declares none" : out;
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
  const nlohmann::json no_objects = nlohmann::json::array();
  const nlohmann::json no_regions = nlohmann::json::object();
  const nlohmann::json& listed = config.contains("objects") ? config["objects"] : no_objects;
  const nlohmann::json& boxes = config.contains("regions") ? config["regions"] : no_regions;
  for (std::size_t i = 0; i < listed.size(); ++i) {
    const std::string id = listed[i].get<std::string>();
    if (!objects.contains(id))
      problems.push_back("/objects/" + std::to_string(i) + ": \"" + id + "\" is not an object of initial_scene.json");
    out.objects.push_back(id);
  }
  for (const auto& [id, box] : boxes.items()) {
    if (!regions.contains(id)) problems.push_back("/regions/" + id + ": not a region of initial_scene.json");
    out.regions.push_back({id, box["center_m"][0].get<double>(), box["center_m"][1].get<double>(),
                           box["size_m"][0].get<double>(), box["size_m"][1].get<double>()});
  }
  if (!out.objects.empty() && out.regions.empty())
    problems.push_back("/regions: missing or empty, expected at least one region box for the objects' poses");
  out.declared = declared_attributes(task);
  if (config.contains("attributes")) {
    for (const auto& [id, names] : config["attributes"].items()) {
      const auto object = out.declared.find(id);
      if (object == out.declared.end()) {
        problems.push_back("/attributes/" + id + ": not an object of initial_scene.json");
        continue;
      }
      for (std::size_t i = 0; i < names.size(); ++i) {
        const std::string name = names[i].get<std::string>();
        const auto type = object->second.find(name);
        if (type == object->second.end())
          problems.push_back("/attributes/" + id + "/" + std::to_string(i) + ": \"" + name + "\" is not an attribute of \"" + id +
                             "\" in initial_scene.json (" + names_of(object->second) + ")");
        else
          out.attributes[id][name] = type->second;
      }
    }
  }
  if (config.contains("attributes") && config["attributes"].empty())
    problems.push_back("/attributes: empty, expected {object: [attribute, ...]}");
  if (out.objects.empty() && !config.contains("attributes"))
    problems.push_back("expected \"objects\" (with \"regions\") for poses or \"attributes\", found neither");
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
  const auto attributes = message.find("attributes");
  if (attributes == message.end() && (poses == message.end() || !poses->is_object()))
    throw std::invalid_argument("pose message: /poses: missing or not an object of {id: {\"position\": [x, y, z]}}");
  if (poses != message.end() && !poses->is_object())
    throw std::invalid_argument("pose message: /poses: not an object of {id: {\"position\": [x, y, z]}}");
  if (attributes != message.end() && !attributes->is_object())
    throw std::invalid_argument("pose message: /attributes: not an object of {id: {attribute: value}}");

  std::map<std::string, Position> seen;  // validate everything before changing anything
  if (poses != message.end())
    for (const auto& id : config_.objects)
      if (const auto pose = poses->find(id); pose != poses->end()) seen.emplace(id, position_of(*pose, "/poses/" + id));
  std::vector<std::tuple<std::string, std::string, nlohmann::json>> values;
  if (attributes != message.end()) {
    for (const auto& [id, fields] : attributes->items()) {
      const std::string at = "/attributes/" + id;
      const auto declared = config_.declared.find(id);
      if (declared == config_.declared.end())
        throw std::invalid_argument("pose message: " + at + ": not an object of initial_scene.json");
      if (!fields.is_object()) throw std::invalid_argument("pose message: " + at + ": expected an object of {attribute: value}");
      const auto taken = config_.attributes.find(id);
      for (const auto& [name, value] : fields.items()) {
        const auto type = declared->second.find(name);
        if (type == declared->second.end())
          throw std::invalid_argument("pose message: " + at + "/" + name + ": not an attribute of \"" + id +
                                      "\" in initial_scene.json (" + names_of(declared->second) + ")");
        if (!has_type(value, type->second))
          throw std::invalid_argument("pose message: " + at + "/" + name + ": found " + value.dump() + ", expected a " +
                                      to_string(type->second) + " (its type in initial_scene.json)");
        if (taken != config_.attributes.end() && taken->second.contains(name)) values.emplace_back(id, name, value);
      }
    }
  }

  nlohmann::json objects = nlohmann::json::object();
  for (const auto& [id, name, value] : values) {
    auto& known = attribute_[id];
    if (const auto it = known.find(name); it != known.end() && it->second == value) continue;
    known[name] = value;
    objects[id][name] = value;
  }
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
