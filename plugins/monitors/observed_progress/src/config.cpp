#include "auraplug/observed_progress/config.hpp"

#include <stdexcept>

namespace aura::observed_progress {
namespace {

[[noreturn]] void fail(const std::string& pointer, const std::string& why) {
  throw std::invalid_argument("observed_progress config: " + pointer + ": " + why);
}

cv::Scalar scalar(const nlohmann::json& v) { return {v[0].get<double>(), v[1].get<double>(), v[2].get<double>()}; }

BodyEdge edge(const std::string& s) {
  if (s == "top") return BodyEdge::top;
  if (s == "left") return BodyEdge::left;
  if (s == "right") return BodyEdge::right;
  return BodyEdge::bottom;
}

HandConfig hands_of(const nlohmann::json& h) {
  HandConfig c;
  for (const auto& r : h.at("ranges")) c.ranges.push_back({scalar(r.at("lo")), scalar(r.at("hi"))});
  c.min_area_px = h.value("min_area_px", c.min_area_px);
  c.body_edge = edge(h.value("body_edge", std::string("bottom")));
  c.hand_offset_px = h.value("hand_offset_px", c.hand_offset_px);
  c.downscale = h.value("downscale", c.downscale);
  c.max_hands = h.value("max_hands", c.max_hands);
  return c;
}

}  // namespace

ProgressConfig parse_config(const nlohmann::json& config, const support::TaskModel& task,
                            const nlohmann::json& scene_objects) {
  ProgressConfig c;
  if (!config.is_object() || !config.contains("hands") || !config.contains("steps"))
    fail("", "expected an object with \"hands\" and \"steps\"");
  c.hands = hands_of(config["hands"]);
  if (config.contains("zones"))
    for (const auto& [id, z] : config["zones"].items()) {
      Zone zone;
      if (z.contains("center_px")) zone.center_px = cv::Point2d(z["center_px"][0].get<double>(), z["center_px"][1].get<double>());
      if (z.contains("radius_px")) zone.radius_px = z["radius_px"].get<double>();
      c.zones[id] = zone;
    }
  c.radius_px = config.value("radius_px", c.radius_px);
  c.dwell_s = config.value("dwell_s", c.dwell_s);
  c.away_s = config.value("away_s", c.away_s);
  c.min_fraction = config.value("min_fraction", c.min_fraction);
  c.world_every_s = config.value("world_every_s", c.world_every_s);
  c.log = config.value("log", c.log);
  if (config.contains("latency_s")) c.latency_s = config["latency_s"].get<double>();
  static const nlohmann::json kEmptyObject = nlohmann::json::object(), kEmptyArray = nlohmann::json::array();
  const auto member = [](const nlohmann::json& j, const char* key, const nlohmann::json& fallback) -> const nlohmann::json& {
    return j.contains(key) ? j[key] : fallback;
  };
  const auto is_object = [&](const std::string& id) { return scene_objects.is_object() && scene_objects.contains(id); };
  for (const auto& [id, s] : config["steps"].items()) {
    const std::string at = "/steps/" + id;
    if (!task.step(id)) fail(at, "unknown step (not in the task's DAG)");
    StepCues cues;
    const nlohmann::json& cue_list = member(s, "cues", kEmptyArray);
    for (std::size_t i = 0; i < cue_list.size(); ++i) {
      const std::string cue = cue_list[i];
      const auto zone = c.zones.find(cue);
      if ((zone == c.zones.end() || !zone->second.center_px) && !is_object(cue))
        fail(at + "/cues/" + std::to_string(i),
             "\"" + cue + "\" is neither a zone with a center_px nor an object of the scene");
      cues.cues.push_back(cue);
    }
    cues.expected_s = s.value("expected_s", 0.0);
    for (const auto& [object, location] : member(s, "done_when", kEmptyObject).items()) {
      if (!is_object(object)) fail(at + "/done_when/" + object, "not an object of the scene");
      cues.done_when[object] = location.get<std::string>();
    }
    const nlohmann::json& sets = member(s, "sets", kEmptyObject);
    for (const auto& [variable, value] : sets.items()) {
      if (!task.variables.count(variable)) fail(at + "/sets/" + variable, "unknown state variable");
      const std::string why = task.check_value(variable, value);
      if (!why.empty()) fail(at + "/sets/" + variable, why);
    }
    cues.sets = sets;
    c.steps[id] = std::move(cues);
  }
  for (const auto& [variable, object] : member(config, "locations", kEmptyObject).items()) {
    if (!task.variables.count(variable)) fail("/locations/" + variable, "unknown state variable");
    if (!is_object(object.get<std::string>())) fail("/locations/" + variable, "\"" + object.get<std::string>() + "\" is not an object of the scene");
    c.locations[variable] = object.get<std::string>();
  }
  return c;
}

}  // namespace aura::observed_progress
