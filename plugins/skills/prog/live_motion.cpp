#include "live_motion.hpp"

#include "aura/action/kinematics.hpp"
#include "robot_json.hpp"

namespace prog {

using nlohmann::json;
namespace act = aura::action;

LiveSceneUse use_live_scene(act::TaskMotionChecker& motions, const json& world, const json& skill_definition,
                            const std::map<std::string, std::string>& parameters) {
  LiveSceneUse use;
  json params = json::object();
  for (const auto& [k, v] : parameters) params[k] = v;
  const std::set<std::string> skip = act::objects_of_skill(skill_definition, params, world);
  use.objects = act::place_world_objects(motions.live_spec(), world, skip, motions.static_scene());
  motions.set_live_objects(use.objects);
  if (!use.objects.empty()) use.log = "live scene: " + use.objects.describe();
  for (const auto& note : use.objects.notes) use.log += (use.log.empty() ? "live scene: " : "; ") + note;
  std::string unsized;
  for (const auto& id : use.objects.unsized) unsized += (unsized.empty() ? "" : ", ") + id;
  if (!unsized.empty())
    use.unsized = "live scene: placed objects with no geometry are not obstacles (declare them in collision_scene.json "
                  "\"objects\"): " + unsized;
  return use;
}

json motion_planned_event(const act::JointMove& move, const act::Step& step, std::uint64_t run, const std::string& skill,
                          double tool_length_m, const std::string& scene) {
  json waypoints = json::array(), tcp = json::array();
  double length = 0.0;
  for (std::size_t i = 0; i < move.planned_path.size(); ++i) {
    const act::Joints& q = move.planned_path[i];
    waypoints.push_back(joints_json(q));
    const Eigen::Vector3d p = act::ur5::forward(q) * Eigen::Vector3d(0.0, 0.0, tool_length_m);
    tcp.push_back({p.x(), p.y(), p.z()});
    if (i) length += (q - move.planned_path[i - 1]).norm();
  }
  return json{{"type", "motion_planned"}, {"run", run}, {"skill", skill}, {"file", step.file}, {"line", step.line},
              {"instruction", step.text}, {"waypoints", waypoints}, {"tcp_m", tcp}, {"length_rad", length},
              {"planning_time_s", move.planning_time_s}, {"scene", scene}};
}

}  // namespace prog
