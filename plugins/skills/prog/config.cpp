// The prog executor's config read into a Config (config.hpp), after the schema accepted it.
#include "config.hpp"

#include <cmath>

#include <aura/plugin.hpp>

#include "aura/json/schema.hpp"
#include "teleop_session.hpp"

namespace prog {

using aura::sdk::Error;
using nlohmann::json;
namespace act = aura::action;

namespace {

std::array<double, 6> six(const json& a) {
  std::array<double, 6> v{};
  for (std::size_t i = 0; i < 6; ++i) v[i] = a[i].get<double>();
  return v;
}

act::UrConfig read_ur(const json& u, const act::SimConfig& sim) {
  act::UrConfig c;
  c.host = u["host"].get<std::string>();
  c.rtde_port = u.value("rtde_port", c.rtde_port);
  c.secondary_port = u.value("secondary_port", c.secondary_port);
  c.dashboard_port = u.value("dashboard_port", c.dashboard_port);
  c.gripper_port = u.value("gripper_port", c.gripper_port);
  c.gripper = u.value("gripper", c.gripper);
  c.rtde_frequency = u.value("rtde_frequency", c.rtde_frequency);
  c.joint_tolerance = u.value("joint_tolerance", c.joint_tolerance);
  c.position_tolerance = u.value("position_tolerance", c.position_tolerance);
  c.orientation_tolerance = u.value("orientation_tolerance", c.orientation_tolerance);
  c.still_velocity = u.value("still_velocity", c.still_velocity);
  c.stop_deceleration = u.value("stop_deceleration", c.stop_deceleration);
  c.gripper_speed = u.value("gripper_speed", c.gripper_speed);
  c.gripper_force = u.value("gripper_force", c.gripper_force);
  c.connect_timeout_s = u.value("connect_timeout_s", c.connect_timeout_s);
  c.reconnect_interval_s = u.value("reconnect_interval_s", c.reconnect_interval_s);
  c.stream_timeout_s = u.value("stream_timeout_s", c.stream_timeout_s);
  c.reply_timeout_s = u.value("reply_timeout_s", c.reply_timeout_s);
  c.heartbeat_register = u.value("heartbeat_register", c.heartbeat_register);
  c.speedj_hold_s = u.value("speedj_hold_s", c.speedj_hold_s);
  c.heartbeat_timeout_s = u.value("heartbeat_timeout_s", c.heartbeat_timeout_s);
  if (c.heartbeat_timeout_s < 5.0 / c.rtde_frequency)
    throw Error(AURA_INVALID_ARGUMENT, "prog: invalid config:\n  /backend/ur/heartbeat_timeout_s: found number " +
                                           json(c.heartbeat_timeout_s).dump() + ", expected at least 5 control periods (" +
                                           json(5.0 / c.rtde_frequency).dump() + " s at rtde_frequency " +
                                           json(c.rtde_frequency).dump() + " Hz)");
  // The motion limits are the executor's own (joint_velocity ... linear_acceleration).
  c.limits.joint_velocity = sim.limits.max_velocity[0];
  c.limits.joint_acceleration = sim.limits.max_acceleration[0];
  c.limits.linear_velocity = sim.linear_velocity;
  c.limits.linear_acceleration = sim.linear_acceleration;
  if (u.contains("force")) {
    const json& f = u["force"];
    if (f.contains("selection"))
      for (std::size_t i = 0; i < 6; ++i) c.force.selection[i] = f["selection"][i].get<int>();
    if (f.contains("wrench")) c.force.wrench = six(f["wrench"]);
    if (f.contains("limits")) c.force.limits = six(f["limits"]);
  }
  return c;
}

}  // namespace

Config read_config(std::string_view text) {
  const json config = text.empty() ? json::object() : json::parse(text, nullptr, false);
  if (config.is_discarded()) throw Error(AURA_INVALID_ARGUMENT, "prog: the config is not valid JSON");
  const auto schema = aura::json::Schema::compile(json::parse(kSchema));
  const auto errors = schema.validate(config);
  if (!errors.empty()) {
    std::string m = "prog: invalid config:";
    for (const auto& e : errors) m += "\n  " + (e.pointer.empty() ? std::string("/") : e.pointer) + ": " + e.message;
    throw Error(AURA_INVALID_ARGUMENT, m);
  }
  Config c;
  c.speed_scale = config.value("speed_scale", 1.0);
  c.sim.control_period_ns = static_cast<std::int64_t>(std::llround(config.value("control_period_s", 0.008) * 1e9));
  c.sim.limits.max_velocity.setConstant(config.value("joint_velocity", 1.05));
  c.sim.limits.max_acceleration.setConstant(config.value("joint_acceleration", 1.4));
  c.sim.linear_velocity = config.value("linear_velocity", 0.25);
  c.sim.linear_acceleration = config.value("linear_acceleration", 1.2);
  c.sim.gripper_stroke_time_s = config.value("gripper_stroke_time_s", 0.7);
  if (const auto timeout = config.find("motion_timeout"); timeout != config.end()) {
    c.motion_timeout_factor = timeout->value("factor", c.motion_timeout_factor);
    c.motion_timeout_margin_s = timeout->value("margin_s", c.motion_timeout_margin_s);
  }
  if (config.contains("initial_joints"))
    for (int i = 0; i < 6; ++i) c.sim.initial_joints[i] = config["initial_joints"][static_cast<std::size_t>(i)].get<double>();
  c.initial_position = config.value("initial_position", "");
  c.live_thread = config.value("live_thread", false);
  c.evidence_rate_hz = config.value("evidence_rate_hz", 5.0);
  c.event_log = config.value("event_log", "");
  c.programs = config.value("programs", "programs");
  c.named_positions = config.value("named_positions", "");
  if (config.contains("planning")) {
    const json& p = config["planning"];
    c.planning.plan_by_default = p.value("default", false);
    c.planning.plan.time_limit_s = p.value("time_limit_s", c.planning.plan.time_limit_s);
    c.planning.plan.seed = p.value("seed", c.planning.plan.seed);
    c.planning.plan.span_rad = p.value("span_rad", c.planning.plan.span_rad);
  }
  c.planning.plan.limits.lower = c.sim.limits.lower;
  c.planning.plan.limits.upper = c.sim.limits.upper;
  if (config.contains("backend") && config["backend"].is_object()) {
    for (const char* sim_only : {"initial_position", "initial_joints", "control_period_s", "gripper_stroke_time_s"})
      if (config.contains(sim_only))
        throw Error(AURA_INVALID_ARGUMENT, std::string("prog: invalid config:\n  /") + sim_only +
                                               ": applies to the \"sim\" backend only (the real arm starts where it is "
                                               "and runs at its controller's rate)");
    c.ur = read_ur(config["backend"]["ur"], c.sim);
  }
  if (config.contains("teleop")) {
    c.teleop = read_teleop_limits(config["teleop"]);
    for (int i = 0; i < 3; ++i)
      if (!(c.teleop.workspace_min[i] < c.teleop.workspace_max[i]))
        throw Error(AURA_INVALID_ARGUMENT, "prog: invalid config:\n  /teleop/workspace: min " + config["teleop"]["workspace"]["min"].dump() +
                                               " must be below max " + config["teleop"]["workspace"]["max"].dump() + " on every axis");
  }
  if (config.contains("separation")) {
    c.separation = config["separation"];
    if (c.ur) c.ur->speed_slider = true;  // the separation monitor sets the speed slider
  }
  return c;
}

}  // namespace prog
