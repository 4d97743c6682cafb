#include "robot_api.hpp"

#include <algorithm>
#include <string>

namespace aura::api {

namespace {

using nlohmann::json;
using runtime::RobotCommand;

constexpr std::size_t kMaxNameChars = 64;

Reply bad(const std::string& message) { return error_reply(400, "malformed_body", message); }

std::string found(const json& value) { return value.dump(-1, ' ', false, json::error_handler_t::replace); }

// A position name as the program language reads one (letters, digits, _ - .).
std::optional<Reply> check_name(const json& name, const char* field) {
  if (!name.is_string() || name.get_ref<const std::string&>().empty())
    return bad(std::string("\"") + field + "\" must be a non-empty position name, found " + (name.is_null() ? "nothing" : found(name)));
  const std::string& text = name.get_ref<const std::string&>();
  if (text.size() > kMaxNameChars)
    return bad(std::string("\"") + field + "\" is " + std::to_string(text.size()) + " characters; at most " +
               std::to_string(kMaxNameChars));
  for (const char c : text) {
    if ((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-' || c == '.') continue;
    return bad(std::string("\"") + field + "\" " + found(name) + ": a position name has letters, digits, _ - and . only");
  }
  return std::nullopt;
}

// Exactly `n` numbers at `field` into `out`.
std::optional<Reply> numbers(const json& value, std::size_t n, const std::string& field, std::vector<double>& out) {
  const bool ok = value.is_array() && value.size() == n &&
                  std::all_of(value.begin(), value.end(), [](const json& v) { return v.is_number(); });
  if (!ok) return bad("\"" + field + "\" must be an array of " + std::to_string(n) + " numbers, found " + found(value));
  for (const auto& v : value) out.push_back(v.get<double>());
  return std::nullopt;
}

std::optional<Reply> read_speed(const json& body, RobotCommand& c) {
  if (!body.contains("speed")) return std::nullopt;
  const json& speed = body["speed"];
  if (!speed.is_number() || speed.get<double>() < 0.01 || speed.get<double>() > 1.0)
    return bad("\"speed\" must be a number in [0.01, 1] (the fraction of the executor's speed), found " + found(speed));
  c.speed = speed.get<double>();
  return std::nullopt;
}

}  // namespace

RobotBody move_body(const json& body) {
  if (auto wrong = only_keys(body, {"position", "linear", "pose", "joints", "speed"})) return *wrong;
  const int targets = int(body.contains("position")) + int(body.contains("pose")) + int(body.contains("joints"));
  if (targets != 1)
    return bad("give exactly one target: \"position\" (a named position), \"pose\" ({\"position\": [x, y, z], "
               "\"orientation\": [qw, qx, qy, qz]}) or \"joints\" (6 angles, rad); found " + std::to_string(targets));
  if (body.contains("linear") && !body.contains("position")) return bad("\"linear\" goes with \"position\" only (a pose moves in a straight line)");
  RobotCommand c;
  if (auto wrong = read_speed(body, c)) return *wrong;
  if (body.contains("position")) {
    c.kind = RobotCommand::Kind::move_to_position;
    if (auto wrong = check_name(body["position"], "position")) return *wrong;
    c.name = body["position"].get<std::string>();
    if (body.contains("linear")) {
      if (!body["linear"].is_boolean()) return bad("\"linear\" must be true or false, found " + found(body["linear"]));
      c.linear = body["linear"].get<bool>();
    }
  } else if (body.contains("pose")) {
    c.kind = RobotCommand::Kind::move_to_pose;
    const json& pose = body["pose"];
    if (!pose.is_object() || !pose.contains("position") || !pose.contains("orientation") || pose.size() != 2)
      return bad("\"pose\" must be {\"position\": [x, y, z], \"orientation\": [qw, qx, qy, qz]}, found " + found(pose));
    if (auto wrong = numbers(pose["position"], 3, "pose.position", c.values)) return *wrong;
    if (auto wrong = numbers(pose["orientation"], 4, "pose.orientation", c.values)) return *wrong;
  } else {
    c.kind = RobotCommand::Kind::move_to_joints;
    if (auto wrong = numbers(body["joints"], 6, "joints", c.values)) return *wrong;
  }
  return c;
}

RobotBody gripper_body(const json& body) {
  if (auto wrong = only_keys(body, {"action", "closure", "speed"})) return *wrong;
  RobotCommand c;
  c.kind = RobotCommand::Kind::gripper;
  if (auto wrong = read_speed(body, c)) return *wrong;
  if (body.contains("action") == body.contains("closure"))
    return bad("give \"action\": \"open\" | \"close\", or \"closure\": a number in [0, 1] (0 open), not both or neither");
  if (body.contains("action")) {
    const json& action = body["action"];
    if (action != "open" && action != "close") return bad("\"action\" must be \"open\" or \"close\", found " + found(action));
    c.values = {action == "close" ? 1.0 : 0.0};
  } else {
    const json& closure = body["closure"];
    if (!closure.is_number() || closure.get<double>() < 0.0 || closure.get<double>() > 1.0)
      return bad("\"closure\" must be a number in [0, 1] (0 open, 1 closed), found " + found(closure));
    c.values = {closure.get<double>()};
  }
  return c;
}

RobotBody teach_body(const json& body) {
  if (auto wrong = only_keys(body, {"name", "replace"})) return *wrong;
  RobotCommand c;
  c.kind = RobotCommand::Kind::teach;
  if (auto wrong = check_name(body.contains("name") ? body["name"] : json(), "name")) return *wrong;
  c.name = body["name"].get<std::string>();
  if (body.contains("replace")) {
    if (!body["replace"].is_boolean()) return bad("\"replace\" must be true or false, found " + found(body["replace"]));
    c.replace = body["replace"].get<bool>();
  }
  return c;
}

json robot_pose_json(const json& snapshot, const json& status, const task::Task& task) {
  const json empty = json::object();
  const json& extensions = snapshot.is_object() && snapshot.contains("extensions") ? snapshot["extensions"] : empty;
  const json& report = extensions.is_object() && extensions.contains("robot") && extensions["robot"].is_object() ? extensions["robot"] : empty;
  const auto field = [&](const char* key) { return report.contains(key) ? report[key] : json(nullptr); };
  json positions = field("positions");
  if (!positions.is_array()) {
    positions = json::array();
    for (const auto& [name, position] : task.named_positions) positions.push_back(name);
  }
  const json& robot = status.is_object() && status.contains("robot") ? status["robot"] : empty;
  return {{"t", snapshot.is_object() && snapshot.contains("t") ? snapshot["t"] : json(nullptr)},
          {"busy", robot.is_object() && robot.value("busy", false)},
          {"command", robot.is_object() && robot.contains("skill") ? robot["skill"] : json(nullptr)},
          {"joints", field("joints")},
          {"tcp", field("tcp")},
          {"gripper", field("gripper")},
          {"moving", field("moving")},
          {"available", field("available")},
          {"positions", positions}};
}

}  // namespace aura::api
