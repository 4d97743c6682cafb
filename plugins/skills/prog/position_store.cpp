#include "position_store.hpp"

#include <aura/plugin.hpp>

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <system_error>

#include "robot_json.hpp"

namespace prog {

using aura::sdk::Error;
using nlohmann::json;
namespace act = aura::action;
namespace fs = std::filesystem;

namespace {

constexpr std::size_t kMaxNameChars = 64;

// Names as the program language reads them: letters, digits, _ - . (docs/programs.md).
std::string name_of(const json& request) {
  const json* name = request.contains("name") ? &request["name"] : nullptr;
  if (!name || !name->is_string() || name->get_ref<const std::string&>().empty())
    throw Error(AURA_INVALID_ARGUMENT, "prog: teach: /name: expected a non-empty position name, found " +
                                           (name ? name->dump() : std::string("nothing")));
  const std::string& text = name->get_ref<const std::string&>();
  if (text.size() > kMaxNameChars)
    throw Error(AURA_INVALID_ARGUMENT, "prog: teach: /name: " + std::to_string(text.size()) + " characters, at most " +
                                           std::to_string(kMaxNameChars));
  for (const char c : text) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-' || c == '.';
    if (!ok) throw Error(AURA_INVALID_ARGUMENT, "prog: teach: /name: found " + name->dump() + ", expected letters, digits, _ - and . only");
  }
  return text;
}

bool replace_of(const json& request) {
  if (!request.contains("replace")) return false;
  if (!request["replace"].is_boolean())
    throw Error(AURA_INVALID_ARGUMENT, "prog: teach: /replace: expected true or false, found " + request["replace"].dump());
  return request["replace"].get<bool>();
}

// The first joint outside the limits, said with its value and its range; "" when none is.
std::string outside(const act::Joints& q, const act::JointLimits& limits) {
  for (int i = 0; i < 6; ++i) {
    if (q[i] >= limits.lower[i] - 1e-9 && q[i] <= limits.upper[i] + 1e-9) continue;
    char text[160];
    std::snprintf(text, sizeof text, "joint %d is %.4f rad, outside its limits [%.4f, %.4f]", i + 1, q[i], limits.lower[i],
                  limits.upper[i]);
    return text;
  }
  return {};
}

json refused(const std::string& name, const char* why, const std::string& message) {
  return {{"action", "teach"}, {"saved", false}, {"name", name}, {"refused", why}, {"message", message}};
}

}  // namespace

PositionStore::PositionStore(act::NamedPositions& positions, fs::path file, Check check)
    : positions_(positions), file_(std::move(file)), check_(std::move(check)), seen_(stamp()) {}

std::optional<PositionStore::Stamp> PositionStore::stamp() const {
  std::error_code ec;
  const auto time = fs::last_write_time(file_, ec);
  if (ec) return std::nullopt;
  const auto size = fs::file_size(file_, ec);
  if (ec) return std::nullopt;
  return Stamp{time, size};
}

bool PositionStore::refresh() {
  const std::optional<Stamp> now = stamp();
  if (!now || now == seen_) return false;  // unchanged, or gone (the positions in memory stay)
  act::NamedPositions loaded;
  try {
    loaded = act::NamedPositions::load(file_);
  } catch (const aura::DiagnosticError& e) {
    throw Error(AURA_INVALID_ARGUMENT, std::string("prog: named positions changed on disk and do not load (the old ones stay): ") + e.what());
  }
  if (const auto problems = check_(loaded, file_.string()); !problems.empty())
    throw Error(AURA_INVALID_ARGUMENT, "prog: named positions changed on disk and do not check (the old ones stay):\n" +
                                           aura::join_diagnostics(problems));
  positions_ = std::move(loaded);
  seen_ = now;
  ++version_;
  return true;
}

json PositionStore::teach(const json& request, const act::RobotState& now, const act::JointLimits& limits) {
  const std::string name = name_of(request);
  const bool replace = replace_of(request);
  for (const auto& [key, value] : request.items())
    if (key != "action" && key != "name" && key != "replace")
      throw Error(AURA_INVALID_ARGUMENT, "prog: teach: unknown field \"" + key + "\"; expected name and replace");
  if (!now.available) throw Error(AURA_BUSY, "prog: teach: the robot is unavailable, so its pose is not known");
  refresh();
  const bool exists = positions_.contains(name);
  if (exists && !replace)
    return refused(name, "duplicate", "a position '" + name + "' exists already in " + file_.string() +
                                          "; send \"replace\": true to overwrite it");
  if (const std::string bad = outside(now.joints, limits); !bad.empty())
    return refused(name, "limits", "'" + name + "' not taught: " + bad);
  act::NamedPosition position;
  position.joints = now.joints;
  position.pose = act::to_pose(act::ur5::forward(now.joints));
  act::NamedPositions single;
  single.set(name, position);
  if (const auto problems = check_(single, file_.string()); !problems.empty())
    return refused(name, "collision", "'" + name + "' not taught:\n" + aura::join_diagnostics(problems));
  try {
    act::append_named_position(file_, name, position);
  } catch (const aura::DiagnosticError& e) {
    throw Error(AURA_ERROR, std::string("prog: teach: ") + file_.string() + " does not load, nothing written: " + e.what());
  } catch (const std::exception& e) {
    throw Error(AURA_ERROR, std::string("prog: teach: nothing written: ") + e.what());
  }
  positions_.set(name, position);
  seen_ = stamp();
  ++version_;
  const json joints = joints_json(now.joints);
  return {{"action", "teach"}, {"saved", true}, {"name", name}, {"replaced", exists}, {"joints", joints},
          {"pose", pose_json(*position.pose)}, {"file", file_.string()},
          {"message", std::string(exists ? "replaced '" : "taught '") + name + "' at joints " + joints.dump() + " in " + file_.string()}};
}

json PositionStore::names() const {
  json out = json::array();
  for (const auto& [name, position] : positions_.entries()) out.push_back(name);
  return out;
}

}  // namespace prog
