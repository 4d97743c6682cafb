// aura/twin/script.hpp -- the performer script of a task (tasks/<task>/twin.json).
//
// The script says how the workspace twin acts a task out (docs/twin.md): the camera
// (resolution, rate, where the robot base is in the image), where regions and objects are
// (metres in the robot base frame, so the robot's named positions line up), how long each
// DAG step takes (with seeded jitter), which objects a step needs at the work region, what
// the human does when one is missing (wait, fetch it after a timeout, ask), which steps
// the robot does (and what the human does when it does not), and the interventions an
// expert robot would make (the ground-truth track).
//
// load_script() checks the file against twin_script_schema() and then against the task
// (every DAG step but the start is scripted, every object/region/skill exists) and throws
// DiagnosticError with every problem (file, JSON pointer, found/expected).
#pragma once

#include <array>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "aura/json/diagnostic.hpp"
#include "aura/task/task.hpp"

namespace aura::twin {

using Vec2 = std::array<double, 2>;  // metres in the robot base frame (x, y)
using Hsv = std::array<int, 3>;      // OpenCV HSV: H 0..179, S and V 0..255

struct RenderConfig {
  int width = 640;
  int height = 360;
  double fps = 10.0;
  std::array<double, 2> base_px{230, 78};  // image position of the robot base
  double px_per_m = 400.0;                 // image right = -y, image down = -x
};

struct RegionLook {
  Vec2 center{};
  Vec2 size{};  // metres along x, y
  Hsv color{};
};

enum class Shape { circle, box };

struct ObjectLook {
  Shape shape = Shape::circle;
  Vec2 size{};  // circle: diameter in size[0]; box: extent along x, y
  Hsv color{};
  std::map<std::string, Vec2> slots;  // region id -> where the object stands there
  bool graspable = true;              // false: the gripper never picks it up (a kettle, a scale)
};

enum class MissingPolicy { wait, fetch, ask };
const char* to_string(MissingPolicy policy);

struct MissingRule {
  MissingPolicy policy = MissingPolicy::fetch;
  double after_s = 5.0;  // how long the human waits before fetching / asking
  double fetch_s = 6.0;  // how long a fetch takes
  std::string ask_text = "Could you bring me the {object}?";
};

// What the human does while doing a step by hand.
struct Activity {
  double duration_s = 0.0;
  double jitter_s = 0.0;                       // uniform in [-jitter, +jitter], seeded
  std::vector<std::string> touch;              // objects the hand visits in turn
  std::map<std::string, std::string> carry;    // object -> region it is carried to
};

struct StepScript {
  std::string id;
  Activity activity;                           // by hand (unused for robot steps with no fallback)
  std::vector<std::string> needs;              // objects that must be at the work region
  std::optional<MissingRule> missing;          // overrides the script's default
  nlohmann::json state = nlohmann::json::object();  // state variables set when it completes
  // object -> attribute -> value, set when it completes (the kettle's lid opened)
  std::map<std::string, std::map<std::string, task::Value>> attributes;
  std::optional<std::string> by_skill;         // the robot does it: completed when this skill succeeds
  // The step completes only when each of these objects is at its region (whoever put it
  // there: the robot's skills, the person's own carry): cuboid_sorting's rearrangement.
  std::map<std::string, std::string> done_when;
  // robot step: the human does it after this wait; done_when step: after this long with
  // no object arriving, the human carries the ones still missing, one after the other
  std::optional<double> fallback_after_s;
};

enum class Anchor { start, end };

struct InterventionScript {
  std::string skill;
  std::string step;
  Anchor at = Anchor::end;
  double offset_s = 0.0;
  nlohmann::json parameters = nlohmann::json::object();  // for a template skill's {params}
};

// Something the human sometimes does of their own accord (seeded): before starting `step`,
// carry objects to a region (e.g. bring the hardener along at the start). The expert then
// has nothing to bring.
struct InitiativeScript {
  std::string step;
  double probability = 1.0;
  double duration_s = 5.0;
  std::map<std::string, std::string> carry;  // object -> region
};

struct HumanLook {
  std::array<Vec2, 2> shoulders{};
  std::array<Vec2, 2> rest{};
  Hsv color{};
  double arm_width_m = 0.05;
};

// The person reaches with one hand into the arm's path: `after_s` after the robot starts
// `skill`, the hand moves from where it is to `to_m` (base frame, metres) in `approach_s`,
// stays `hold_s`, and goes back in `approach_s`.
struct ReachScript {
  std::string skill;
  double after_s = 0.0, approach_s = 1.0, hold_s = 1.0;
  std::size_t hand = 0;
  std::array<double, 3> to_m{};
};

// With "keypoints" the twin emits the operator's body keypoints in 3D every tick, as
// {"t", "type": "human_keypoints", "frame": "robot_base", "names", "points"} (the sim_poses
// monitor makes them evidence for speed and separation monitoring): shoulders at
// shoulder_z_m, hands at hand_z_m, elbows halfway, the head above the shoulders' middle.
struct KeypointsScript {
  double shoulder_z_m = 0.3, hand_z_m = 0.05;
  std::vector<ReachScript> reaches;
};

struct Script {
  std::string file;
  std::uint64_t seed = 1;
  RenderConfig render;
  std::string work_region;
  std::map<std::string, RegionLook> regions;
  std::map<std::string, ObjectLook> objects;
  HumanLook human;
  MissingRule missing;
  std::map<std::string, StepScript> steps;  // every DAG node but the start
  std::vector<InterventionScript> interventions;
  std::vector<InitiativeScript> initiatives;
  double tail_s = 3.0;  // frames rendered after the terminal step
  // Simulated seconds without a step changing before the twin gives up: advance() throws,
  // naming the step the person is stuck at, so a scenario that can never finish (a `wait`
  // policy for an object nobody brings) ends the run with an error instead of running forever.
  double stall_s = 600.0;
  bool emit_poses = false;  // also emit object_poses events (for the sim_poses monitor)
  bool emit_attributes = false;  // also emit object_attributes events (for the sim_poses monitor)
  std::optional<KeypointsScript> keypoints;  // also emit human_keypoints events

  const StepScript* step(std::string_view id) const;
};

// The JSON Schema of twin.json (draft 2020-12 subset of aura/json/schema.hpp).
const nlohmann::json& twin_script_schema();

// Parses and checks `document` (read from `file`) against `task`.
Script parse_script(const nlohmann::json& document, const std::string& file, const task::Task& task);
// Reads <task.dir>/twin.json (or `file` when given).
Script load_script(const task::Task& task, const std::optional<std::filesystem::path>& file = std::nullopt);

}  // namespace aura::twin
