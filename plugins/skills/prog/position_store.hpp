// The prog executor's named positions as one store (docs/robot.md, "Teach-in"): what
// programs are parsed with, taught into by maintain {"action": "teach"}, and read again when
// the file changes on disk, so a program sees a name taught (or added by hand) in the same
// run, without a restart.
//
// teach {"action": "teach", "name": NAME, "replace": false}: the arm's joints now (and
// their forward kinematics as the pose) under NAME, checked against the joint limits and
// the collision scene, written with append_named_position (atomic: the old file or the new
// one, never a mix). A refusal is an answer, not an error:
//   {"action": "teach", "saved": false, "name", "refused": "duplicate" | "limits" |
//    "collision", "message"}
//   {"action": "teach", "saved": true, "name", "replaced", "joints", "pose", "file", "message"}
// A request that is not such an object is AURA_INVALID_ARGUMENT; a write that fails,
// AURA_ERROR (the file is then unchanged). refresh() reloads the file when its modification
// time or size differs from what was last read or written; a file that does not load or
// check is refused whole (AURA_INVALID_ARGUMENT naming every problem) and the positions stay.
// THREAD: the executor's lock.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "aura/action/kinematics.hpp"
#include "aura/action/named_positions.hpp"
#include "aura/action/robot_backend.hpp"
#include "aura/json/diagnostic.hpp"

namespace prog {

class PositionStore {
 public:
  // The problems of `positions` (the limits and the scene), reported at `file`.
  using Check = std::function<std::vector<aura::Diagnostic>(const aura::action::NamedPositions& positions,
                                                             const std::string& file)>;

  // `positions` is the executor's (programs and the motion checker refer to it); `file`
  // the named_positions.json it came from (it may not exist yet).
  PositionStore(aura::action::NamedPositions& positions, std::filesystem::path file, Check check);

  // True when the file was read again.
  bool refresh();
  nlohmann::json teach(const nlohmann::json& request, const aura::action::RobotState& now,
                       const aura::action::JointLimits& limits);

  // Counts every change (a teach-in, a reload): telemetry lists the names again when it moves.
  std::uint64_t version() const { return version_; }
  nlohmann::json names() const;
  const std::filesystem::path& file() const { return file_; }

 private:
  struct Stamp {
    std::filesystem::file_time_type time;
    std::uintmax_t size = 0;
    bool operator==(const Stamp&) const = default;
  };
  std::optional<Stamp> stamp() const;

  aura::action::NamedPositions& positions_;
  std::filesystem::path file_;
  Check check_;
  std::optional<Stamp> seen_;
  std::uint64_t version_ = 1;
};

}  // namespace prog
