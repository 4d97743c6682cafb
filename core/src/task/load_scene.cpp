// initial_scene.json (regions, objects, agents, relations) and named_positions.json.
#include "loader_impl.hpp"

namespace aura::task::detail {

void Loader::build_scene(const Document& doc) {
  task_.scene_json = doc.json;
  Scene& scene = task_.scene;
  std::map<std::string, std::string> id_at;  // every id in the scene -> pointer
  auto claim = [&](const std::string& id, const std::string& at) {
    if (id == "unknown" || id == "steps" || id == "none") {
      error(doc, at, "found the reserved id " + quote_text(id) + ", expected another name (unknown, none and steps are reserved)");
      return false;
    }
    auto [it, fresh] = id_at.emplace(id, at);
    if (!fresh) error(doc, at, "found the id " + quote_text(id) + " again (first at " + it->second +
                                   "), expected ids unique across regions, objects and agents");
    return fresh;
  };
  auto each = [&](const char* key, auto&& build) {
    const json* items = member(doc.json, key);
    if (!items || !items->is_array()) return;
    for (std::size_t i = 0; i < items->size(); ++i)
      if ((*items)[i].is_object()) build((*items)[i], child(std::string("/") + key, i));
  };
  each("regions", [&](const json& r, const std::string& at) {
    Region region{string_or(r, "id"), string_or(r, "kind"), string_or(r, "description"), json::object()};
    for (const auto& [k, v] : r.items())
      if (k.rfind("x-", 0) == 0) region.extensions[k] = v;
    if (!region.id.empty() && claim(region.id, child(at, "id"))) scene.regions.push_back(std::move(region));
  });
  each("agents", [&](const json& a, const std::string& at) {
    Agent agent;
    agent.id = string_or(a, "id");
    agent.kind = string_or(a, "kind") == "robot" ? AgentKind::robot : AgentKind::human;
    agent.description = string_or(a, "description");
    agent.status = string_or(a, "status");
    if (agent.kind == AgentKind::robot && agent.status.empty()) agent.status = "idle";
    if (agent.kind == AgentKind::human && member(a, "status"))
      error(doc, child(at, "status"), "found \"status\" on a human agent, expected it only on robot agents");
    if (!agent.id.empty() && claim(agent.id, child(at, "id"))) scene.agents.push_back(std::move(agent));
  });
  std::vector<std::pair<std::string, std::string>> locations;  // object location -> pointer
  each("objects", [&](const json& o, const std::string& at) {
    Object object;
    object.id = string_or(o, "id");
    object.object_class = string_or(o, "class");
    object.description = string_or(o, "description");
    object.location = string_or(o, "location");
    if (const json* attributes = member(o, "attributes"); attributes && attributes->is_object()) {
      for (const auto& [name, value] : attributes->items()) {
        if (name == "location" || name == "status") {
          error(doc, child(child(at, "attributes"), name), "found the attribute " + quote_text(name) +
                                                               ", expected another name (location is the object's own field)");
          continue;
        }
        if (auto v = value_from_json(value)) object.attributes.emplace(name, *v);
      }
    }
    for (const auto& [k, v] : o.items())
      if (k.rfind("x-", 0) == 0) object.extensions[k] = v;
    locations.emplace_back(object.location, child(at, "location"));
    if (!object.id.empty() && claim(object.id, child(at, "id"))) scene.objects.push_back(std::move(object));
  });
  const std::vector<std::string> location_values = scene.location_values();
  for (const auto& [location, at] : locations)
    if (!location.empty() && std::find(location_values.begin(), location_values.end(), location) == location_values.end())
      error(doc, at, "found the location " + quote_text(location) + ", expected a region id, an agent id or \"unknown\": " +
                         join(location_values));
  for (const Object& object : scene.objects) {
    auto it = object.attributes.find("held_by");
    if (it == object.attributes.end()) continue;
    const auto* holder = std::get_if<std::string>(&it->second);
    if (!holder || (*holder != "none" && !scene.find_agent(*holder)))
      error(doc, child(child(id_at[object.id].substr(0, id_at[object.id].rfind('/')), "attributes"), "held_by"),
            "found " + describe_value(it->second) + ", expected an agent id or \"none\"");
  }
  each("relations", [&](const json& r, const std::string& at) {
    Relation relation{string_or(r, "subject"), string_or(r, "relation"), string_or(r, "object")};
    for (const char* key : {"subject", "object"}) {
      const std::string id = key[0] == 's' ? relation.subject : relation.object;
      if (!id.empty() && !id_at.count(id))
        error(doc, child(at, key), "found " + quote_text(id) + ", expected a region, object or agent id");
    }
    scene.relations.push_back(std::move(relation));
  });
  const bool has_robot = std::any_of(scene.agents.begin(), scene.agents.end(), [](const Agent& a) { return a.kind == AgentKind::robot; });
  if (!has_robot && member(doc.json, "agents"))
    error(doc, "/agents", "found no agent of kind \"robot\", expected one (skills run on it; its status is robot.status)");
}

void Loader::build_positions(const Document& doc) {
  task_.named_positions_json = doc.json;
  const json* positions = member(doc.json, "positions");
  if (!positions || !positions->is_object()) return;
  for (const auto& [name, p] : positions->items()) {
    if (!p.is_object()) continue;
    const std::string at = child("/positions", name);
    NamedPosition position;
    position.name = name;
    position.description = string_or(p, "description");
    if (const json* joints = member(p, "joints"); joints && joints->is_array() && joints->size() == 6) {
      std::array<double, 6> values{};
      bool ok = true;
      for (std::size_t i = 0; i < 6; ++i) {
        if (!(*joints)[i].is_number()) ok = false;
        else values[i] = (*joints)[i].get<double>();
      }
      if (ok) position.joints = values;
    }
    if (const json* pose = member(p, "pose"); pose && pose->is_object()) {
      const json* xyz = member(*pose, "position");
      const json* q = member(*pose, "orientation");
      if (xyz && q && xyz->is_array() && q->is_array() && xyz->size() == 3 && q->size() == 4) {
        Pose value;
        bool ok = true;
        for (std::size_t i = 0; i < 3; ++i) ok = ok && (*xyz)[i].is_number();
        for (std::size_t i = 0; i < 4; ++i) ok = ok && (*q)[i].is_number();
        if (ok) {
          for (std::size_t i = 0; i < 3; ++i) value.position[i] = (*xyz)[i].get<double>();
          double norm = 0;
          for (std::size_t i = 0; i < 4; ++i) {
            value.orientation[i] = (*q)[i].get<double>();
            norm += value.orientation[i] * value.orientation[i];
          }
          norm = std::sqrt(norm);
          if (std::abs(norm - 1.0) > 1e-3)
            error(doc, child(child(at, "pose"), "orientation"),
                  "found a quaternion of norm " + format_value(Value(norm)) + ", expected a unit quaternion [w, x, y, z]");
          else position.pose = value;
        }
      }
    }
    if (!member(p, "joints") && !member(p, "pose"))
      error(doc, at, "found neither \"joints\" nor \"pose\", expected at least one of them");
    task_.named_positions.emplace(name, std::move(position));
  }
}

}  // namespace aura::task::detail
