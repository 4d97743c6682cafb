// aura/action/named_positions.hpp -- the task's named joint and Cartesian positions.
//
// named_positions.json: {"positions": {"home": {"joints": [6 radians]},
//   "storage_pick": {"pose": {"position": [x, y, z], "orientation": [qw, qx, qy, qz]},
//                    "joints": [optional IK reference]}}}
// Every entry has joints, a pose, or both; quaternions must be unit (1e-3). The file and each
// entry may carry a "description" string; other unknown fields are errors unless prefixed
// "x-". Loading reports every problem as a Diagnostic with its
// JSON pointer.
//
// Teach-in: append_named_position() adds (or replaces) one entry and rewrites the file
// atomically -- the new content goes to "<file>.tmp", is fsync'ed, then renamed over the
// file and the directory is fsync'ed. A crash at any point leaves either the old or the new
// file, never a mix; a stale or truncated "<file>.tmp" is ignored and overwritten.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "aura/action/kinematics.hpp"
#include "aura/json/diagnostic.hpp"

namespace aura::action {

struct NamedPosition {
  std::optional<Joints> joints;
  std::optional<Pose> pose;
};

class NamedPositions {
 public:
  NamedPositions() = default;

  // Throws DiagnosticError with every problem; `file` names the source in diagnostics.
  static NamedPositions from_json(const nlohmann::json& document, const std::string& file);
  static NamedPositions load(const std::filesystem::path& file);

  const NamedPosition* find(const std::string& name) const;
  bool contains(const std::string& name) const { return find(name) != nullptr; }
  const std::map<std::string, NamedPosition>& entries() const { return entries_; }
  void set(const std::string& name, NamedPosition position);

  // The entry's pose: its own, or FK of its joints.
  Pose pose_of(const NamedPosition& position) const;

 private:
  std::map<std::string, NamedPosition> entries_;
};

nlohmann::json to_json(const NamedPosition& position);

// Teach-in: adds or replaces `name` in the file (created when missing) atomically, keeping
// the other entries and their order untouched. Throws DiagnosticError if the existing file
// is invalid, std::runtime_error on an I/O failure (the original file is then unchanged).
void append_named_position(const std::filesystem::path& file, const std::string& name,
                           const NamedPosition& position);

}  // namespace aura::action
