#include "auraplug/sim_poses/human_keypoints.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace aura::sim_poses {

namespace {

[[noreturn]] void bad(const std::string& pointer, const nlohmann::json& found, const std::string& expected) {
  throw std::invalid_argument("human_keypoints " + pointer + ": found " + found.dump() + ", expected " + expected);
}

bool finite_number(const nlohmann::json& v) { return v.is_number() && std::isfinite(v.get<double>()); }

}  // namespace

nlohmann::json human_keypoints_patch(const nlohmann::json& m, const char* source) {
  if (!m.contains("t") || !finite_number(m["t"])) bad("/t", m.value("t", nlohmann::json()), "the time seen (seconds)");
  if (m.value("frame", nlohmann::json()) != "robot_base")
    bad("/frame", m.value("frame", nlohmann::json()), "\"robot_base\" (metres in the robot base frame)");
  const nlohmann::json& points = m.value("points", nlohmann::json());
  const nlohmann::json& names = m.value("names", nlohmann::json());
  if (!points.is_array() || points.size() > 33) bad("/points", points, "an array of at most 33 [x, y, z]");
  if (!names.is_array() || names.size() != points.size())
    bad("/names", names, std::to_string(points.size()) + " names, one per point");
  for (std::size_t i = 0; i < points.size(); ++i) {
    const nlohmann::json& p = points[i];
    if (!p.is_array() || p.size() != 3 || !finite_number(p[0]) || !finite_number(p[1]) || !finite_number(p[2]))
      bad("/points/" + std::to_string(i), p, "[x, y, z] in metres");
    if (!names[i].is_string() || names[i].get_ref<const std::string&>().empty())
      bad("/names/" + std::to_string(i), names[i], "a non-empty name");
  }
  return {{"extensions",
           {{"human_keypoints",
             {{"t", m["t"]}, {"frame", "robot_base"}, {"names", names}, {"points", points}, {"source", source}}}}}};
}

}  // namespace aura::sim_poses
