// aura/twin/person_view.hpp -- what an episode records: the person's side only (paper §5.4).
//
// An episode made with the expert robot must not hand the expert's activity to what an
// engine or a model sees (replay, the intent monitor's ground-truth previous state, a
// prompt), or the offline run is scored on a decision it was shown. Robot-derived here:
//   - the steps the robot does (a twin.json step with "by_skill": its status follows the
//     expert's run of that skill);
//   - the state variable "robot_status", and every variable a robot step's "state" sets
//     (hand_layup's "consolidated" flips when the expert's roller run ends);
//   - and, recomputed rather than dropped, "predicted_next_action" (the first pending step
//     the person does, in DAG order) and "current_phase" (the phase of the person's current
//     step, else of that next one), which the twin otherwise derives from robot steps too.
// What stays: the person's steps and the variables their steps set, and what a camera sees
// of the objects ("<object>_location", including "robot" while the arm carries one).
// PersonView filters the twin's step_state events one by one (an event left with no change
// is dropped, so its time cannot carry a robot boundary either) and rebuilds annotations'
// "steps" and "state_keyframes" from the filtered events; "interventions" (the expert
// track, which only the scorer reads) stay as they are. docs/evaluation.md, "No leak".
#pragma once

#include <optional>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "aura/task/task.hpp"
#include "aura/twin/script.hpp"

namespace aura::twin {

struct RobotDerived {
  std::set<std::string> steps;      // step ids the robot does
  std::set<std::string> variables;  // state variables withheld
};

RobotDerived robot_derived(const task::Task& task, const Script& script);

class PersonView {
 public:
  PersonView(const task::Task& task, const Script& script);

  // A step_state event as the person's side: robot steps and withheld variables removed,
  // the derived variables recomputed; nullopt when nothing the person's side shows changed
  // since the previous event that passed. Other events pass unchanged.
  std::optional<nlohmann::json> filter(const nlohmann::json& event);

  // annotations.json with "steps" without robot steps and "state_keyframes" rebuilt from the
  // events that passed filter(), plus "withheld": {"steps": [...], "variables": [...]}.
  nlohmann::json annotations(nlohmann::json twin_annotations) const;

  const RobotDerived& withheld() const { return derived_; }

 private:
  const task::Task& task_;
  RobotDerived derived_;
  std::vector<std::string> order_;
  nlohmann::json last_steps_, last_state_;
  nlohmann::json keyframes_ = nlohmann::json::array();
};

}  // namespace aura::twin
