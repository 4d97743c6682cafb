// aura/task/snapshot_view.hpp -- reading a world snapshot's JSON as task expressions see it.
//
// The decision engine and the affordance monitor (plugins, which link aura_task but never
// aura_world) and the runtime's manual-trigger gates all read the world through this one
// view, so they see one world (auraplug/support/snapshot_view.hpp forwards to it).
// A plugin never sees the WorldModel object, only the snapshot JSON of
// docs/world-model.md ("Snapshot"). SnapshotView resolves expression fields over it:
//   <variable>            state.<variable>
//   steps.<node>          steps.<node>
//   robot.status          robot.status (the robot agent)
//   <object>.<attribute>  objects.<object>.<attribute>   (location included)
//   <agent>.<attribute>   agents.<agent>.<attribute>
// plus what the runtime publishes under extensions.skills.<id> ({"status":
// "running|succeeded|failed|cancelled", "runs": N, ...}), the cycle's events, the
// clock t and the last decision. A missing or non-scalar field is unknown (nullopt).
// The view borrows the JSON: it must outlive the view. Lookups never allocate for keys.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "aura/task/expression.hpp"

namespace aura::task {

struct SkillRun {
  std::string_view status;  // "" (never run), "running", "succeeded", "failed", "cancelled"
  std::int64_t runs = 0;
  std::int64_t recovered = 0;  // failed runs an operator's recovery forgave (a safety stop ended them)
  std::int64_t attempts() const { return runs - recovered; }
};

class SnapshotView final : public FieldResolver {
 public:
  explicit SnapshotView(const nlohmann::json& snapshot);

  std::optional<Value> lookup(std::string_view field) const override;

  double t() const { return t_; }
  std::string_view robot_status() const;           // "" when the snapshot has none
  std::string_view step(std::string_view id) const;  // "" when unknown
  // An object's attribute as a string ("" when absent or not a string).
  std::string_view object_string(std::string_view object, std::string_view attribute) const;
  SkillRun skill_run(std::string_view skill) const;
  // Failed or cancelled runs of `skill` with exactly these arguments, less those a recovery
  // forgave ("recovered"), from
  // extensions.skills.<id>.instances; 0 when none is recorded. The arguments are converted
  // to JSON only when the skill has such records (the per-decision gates call this for
  // every argument set of a template).
  std::int64_t argument_failures(std::string_view skill, const std::map<std::string, Value>& arguments) const;
  // The latest extensions.skills.<id>.last_end (a run's end time); nullopt when none ended.
  std::optional<double> last_skill_end() const;
  const nlohmann::json& events() const;               // always an array
  const nlohmann::json& last_decision() const;        // always an object
  const nlohmann::json& monitors() const;             // always an object
  bool complete() const;
  const nlohmann::json& json() const { return snapshot_; }

 private:
  const nlohmann::json& snapshot_;
  double t_ = 0.0;
  const nlohmann::json* state_ = nullptr;
  const nlohmann::json* objects_ = nullptr;
  const nlohmann::json* agents_ = nullptr;
  const nlohmann::json* robot_ = nullptr;
  const nlohmann::json* steps_ = nullptr;
  const nlohmann::json* skills_ = nullptr;
};

}  // namespace aura::task
