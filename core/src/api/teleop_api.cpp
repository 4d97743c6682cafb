#include "teleop_api.hpp"

#include <cmath>

namespace aura::api {

namespace {

using nlohmann::json;
using runtime::Teleop;

Reply bad(const std::string& message) { return error_reply(400, "malformed_body", message); }

std::variant<runtime::TeleopMotion, Reply> motion_of(const json& body) {
  if (auto wrong = only_keys(body, {"twist", "deadman", "gripper"})) return *wrong;
  runtime::TeleopMotion m;
  const json twist = body.value("twist", json());
  if (!twist.is_array() || twist.size() != 6)
    return bad("\"twist\" must be 6 numbers [vx, vy, vz, wx, wy, wz] (m/s, rad/s, robot base frame), found " + twist.dump());
  for (std::size_t i = 0; i < 6; ++i) {
    if (!twist[i].is_number() || !std::isfinite(twist[i].get<double>()))
      return bad("\"twist\"[" + std::to_string(i) + "] must be a finite number, found " + twist[i].dump());
    m.twist[i] = twist[i].get<double>();
  }
  const json deadman = body.value("deadman", json());
  if (!deadman.is_boolean()) return bad("\"deadman\" must be true (held) or false (released), found " + deadman.dump());
  m.deadman = deadman.get<bool>();
  if (body.contains("gripper")) {
    const json& g = body["gripper"];
    if (!g.is_number() || g.get<double>() < 0.0 || g.get<double>() > 1.0)
      return bad("\"gripper\" must be a closure in [0, 1] (0 open), found " + g.dump());
    m.gripper = g.get<double>();
  }
  return m;
}

}  // namespace

bool is_teleop_post(std::string_view path) {
  return path == "/api/teleop/start" || path == "/api/teleop/end" || path == "/api/teleop/label" ||
         path == "/api/teleop/input";
}

std::variant<runtime::Command, Reply> teleop_post(std::string_view path, const json& body, runtime::RuntimeControl& control,
                                                  const std::string& origin) {
  if (path == "/api/teleop/input") {
    auto motion = motion_of(body);
    if (auto* wrong = std::get_if<Reply>(&motion)) return std::move(*wrong);
    const runtime::CommandResult result = control.teleop_input(std::get<runtime::TeleopMotion>(motion));
    if (result.code == "malformed_input") return bad(result.message);
    return command_reply(result);
  }
  Teleop request;
  request.origin = origin;
  if (path == "/api/teleop/start") {
    if (auto wrong = only_keys(body, {"cancel_running"})) return *wrong;
    const json cancel = body.value("cancel_running", json(false));
    if (!cancel.is_boolean()) return bad("\"cancel_running\" must be true or false, found " + cancel.dump());
    request.kind = Teleop::Kind::start;
    request.cancel_running = cancel.get<bool>();
  } else if (path == "/api/teleop/end") {
    if (auto wrong = only_keys(body, {})) return *wrong;
    request.kind = Teleop::Kind::end;
  } else {
    if (auto wrong = only_keys(body, {"skill", "end"})) return *wrong;
    const bool end = body.contains("end");
    if (end == body.contains("skill"))
      return bad("give either \"skill\": the task skill whose intervention starts, or \"end\": true");
    if (end && body["end"] != json(true)) return bad("\"end\" must be true, found " + body["end"].dump());
    if (!end && (!body["skill"].is_string() || body["skill"].get_ref<const std::string&>().empty()))
      return bad("\"skill\" must be a skill id, found " + body["skill"].dump());
    request.kind = end ? Teleop::Kind::label_end : Teleop::Kind::label_start;
    if (!end) request.skill = body["skill"].get<std::string>();
  }
  return runtime::Command{std::move(request)};
}

json teleop_state_json(const json& snapshot) {
  const json* extensions = snapshot.contains("extensions") ? &snapshot["extensions"] : nullptr;
  json teleop = extensions && extensions->contains("teleop") ? (*extensions)["teleop"] : json::object();
  json out = {{"active", teleop.value("active", false)},
              {"run", teleop.value("run", json())},
              {"label", teleop.value("label", json())},
              {"interventions", teleop.value("interventions", 0)},
              {"mode", "program"},
              {"arm", nullptr}};
  if (extensions && extensions->contains("robot") && (*extensions)["robot"].is_object()) {
    const json& robot = (*extensions)["robot"];
    out["mode"] = robot.value("mode", std::string("program"));
    out["arm"] = robot.value("teleop", json());
  }
  return out;
}

}  // namespace aura::api
