// aura/action/program.hpp -- the .prog robot-program language (paper §4.1.1; docs/programs.md).
//
// parse_program() turns program text into a flat, runnable Program: {key} tokens are
// substituted from the parameters, sub-programs named by `call` are read, checked and
// inlined, if/elif/else blocks become conditional jumps. Every mistake is reported as a
// Diagnostic (file:line:column, what was found, what was expected); a program with any
// diagnostic yields no Program at all, so nothing of it can run.
//
// With `parameters` unset (template check, as `aura-host --check-program` does for a file
// no skill invokes) {key} tokens are accepted unresolved and the arguments holding them are
// checked for syntax only.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "aura/action/kinematics.hpp"
#include "aura/action/named_positions.hpp"
#include "aura/json/diagnostic.hpp"

namespace aura::action {

// movetojoint([...]) and movej([...]): joint-space move to explicit joints. `plan` is the
// optional `plan=true|false` argument: may a colliding move be planned around the obstacles
// (motion_guard.hpp)? Unset: the executor's default.
struct MoveJoints {
  Joints target;
  std::optional<bool> plan;
};
// movej(NAME): joint-space move to a named position (its joints, or the IK solution of its
// pose closest to the current joints).
struct MoveNamedJoints {
  std::string name;
  std::optional<bool> plan;
};
// movetopose([...], [...]) and movel([...], [...]): straight-line Cartesian move.
struct MovePose {
  Pose target;
};
// movel(NAME): straight-line Cartesian move to a named position's pose.
struct MoveNamedPose {
  std::string name;
};
// moverelative(NAME, DIR, d): joint-space move to the reference pose shifted by `offset`
// (metres, base frame), solved by the regularized IK of Eq. 8 seeded at the reference.
struct MoveRelative {
  std::string reference;
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
};
// The bounds the parser enforces: a wait of at most an hour (seconds to nanoseconds can then
// never overflow), a speed of at least 1 % (the slowest full-range joint move stays minutes).
inline constexpr double kMaxWaitSeconds = 3600.0;
inline constexpr double kMinSpeedFraction = 0.01;

struct Wait {
  double seconds = 0.0;  // [0, kMaxWaitSeconds]
};
// gripper(p), opengripper (p = 0), closegripper (p = 1). 0 open, 1 closed.
struct SetGripper {
  double position = 0.0;
};
struct SetSpeed {
  double fraction = 1.0;  // [kMinSpeedFraction, 1]
};
struct SetCompliant {
  bool on = false;
};
struct Stop {};

struct Condition {
  enum class Kind { gripper_closed, gripper_open, near };
  Kind kind = Kind::gripper_closed;
  bool negated = false;
  std::string name;          // near: the named position
  double tolerance = 0.05;   // near: rad, largest joint difference
};
// Evaluates `condition`; when false, continues at `target` (a step index).
struct JumpUnless {
  Condition condition;
  std::size_t target = 0;
};
struct Jump {
  std::size_t target = 0;
};
// Markers around an inlined sub-program, for progress and the event log.
struct EnterCall {
  std::string program;
};
struct ExitCall {};

using Operation = std::variant<MoveJoints, MoveNamedJoints, MovePose, MoveNamedPose, MoveRelative,
                               Wait, SetGripper, SetSpeed, SetCompliant, Stop, JumpUnless, Jump,
                               EnterCall, ExitCall>;

struct Step {
  Operation operation;
  std::string program;  // name of the program the instruction is written in
  std::string file;
  int line = 0;
  int column = 0;
  std::string text;  // the instruction after parameter substitution
};

struct Program {
  std::string name;  // file stem
  std::string file;
  std::vector<Step> steps;
};

// Reads a sub-program for `call NAME`: returns {file, text} or nullopt when there is none.
using ProgramResolver =
    std::function<std::optional<std::pair<std::string, std::string>>(const std::string& name,
                                                                     const std::string& caller_file)>;

// The default resolver: NAME.prog beside the calling file.
ProgramResolver sibling_file_resolver();

struct ParseOptions {
  // Names are checked against these; nullptr = any name accepted (syntax check only).
  const NamedPositions* positions = nullptr;
  // {key} substitutions; nullopt = template check (tokens accepted unresolved).
  std::optional<std::map<std::string, std::string>> parameters = std::map<std::string, std::string>{};
  ProgramResolver resolver = sibling_file_resolver();
  JointLimits limits = JointLimits::ur5();
  int max_call_depth = 16;
};

struct ParseResult {
  std::optional<Program> program;  // set only when diagnostics is empty
  std::vector<Diagnostic> diagnostics;
  bool ok() const { return program.has_value(); }
};

ParseResult parse_program(std::string_view text, const std::string& file,
                          const ParseOptions& options = {});
ParseResult load_program(const std::filesystem::path& file, const ParseOptions& options = {});

// The text a JSON parameter value substitutes: strings as they are, anything else as JSON.
std::map<std::string, std::string> parameters_from_json(const nlohmann::json& parameters);

// Base-frame unit vector of a direction word (up down left right forward back), or nullopt.
std::optional<Eigen::Vector3d> direction_vector(std::string_view word);

}  // namespace aura::action
