// auraplug/observed_progress/progress.hpp -- step progress inferred from what the camera
// sees, with no model: the model-free intent of issue 24.
//
// Inputs, and nothing else: the hands found in each frame (hands.hpp), the world model's
// view of the objects (perception's centroids in extensions.x-perception and the objects'
// locations) and the world's step statuses (which the robot's skill effects also advance),
// and the task's DAG with each step's cues and expected duration (config.hpp).
//
// Rules, applied each frame at media time t. A hand is *at* a zone when it has been within
// the zone's radius of its centre (perception's centroid of that object when seen, else the
// config's centre_px) for dwell_s. Candidates are the pending steps whose dependencies are
// all completed (or the active step). With an active step A, started at tA:
//  1. A's done_when holds (every listed object at its location)          -> A completes;
//  2. a candidate N's first cue is at a hand, that cue is away from all of A's cues
//     and t - tA >= min_fraction * A.expected_s                           -> A completes, N starts;
//  3. N's first cue is at a hand and t - tA >= A.expected_s (same place: the prior decides)
//                                                                         -> A completes, N starts;
//  4. no hand has been near any of A's cues for away_s and t - tA >= min_fraction * expected_s
//     (the person put it down; a step with a done_when waits for it)     -> A completes.
// Without an active step, the first candidate in DAG order whose first cue is at a hand
// starts. A step with no cues completes as soon as its dependencies have (the DAG's start,
// task_complete). A step the world reports completed (a robot skill's effects) is adopted.
// A completion applies the step's `sets`; `locations` mirror objects' locations into
// state variables. Statuses only advance, as the world's step reducer does.
//
// Belief: current action = the active step or "idle"; next action = the first candidate
// after it in DAG order, its confidence = fit / candidates, where fit is the share of the
// frames of the last completed step in which a hand was near one of its cues (0.5 before
// any) and candidates the number of steps that could come next. It changes only with the
// steps, so a steady scene emits nothing.
#pragma once

#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "auraplug/observed_progress/config.hpp"
#include "auraplug/support/task_model.hpp"

namespace aura::observed_progress {

// What the monitor reads of the world (read_world's JSON).
struct WorldView {
  std::map<std::string, cv::Point2d> centroids;      // perception's x-perception objects that are visible
  std::map<std::string, std::string> locations;      // objects.<id>.location
  std::map<std::string, std::string> steps;          // steps.<id>
  static WorldView from_snapshot(const nlohmann::json& snapshot);
};

struct Belief {
  std::map<std::string, std::string> steps;
  std::string current_action = "idle";
  std::string next_action = "none";
  double next_confidence = 0.0;
  nlohmann::json state = nlohmann::json::object();
  std::string why;  // the rule of the last change

  nlohmann::json record(double t) const;  // one intent.jsonl line
};

class ProgressTracker {
 public:
  // `writable`: the state variables it may write (no other monitor owns them).
  ProgressTracker(ProgressConfig config, support::TaskModel task, std::set<std::string> writable);

  void set_world(const WorldView& world);
  // One frame's hands; true when the belief changed. A hand is near a zone when its palm or
  // its fingertip is within the radius (an object drawn over the palm hides part of it).
  bool update(double t, const std::vector<Hand>& hands);

  const Belief& belief() const { return belief_; }
  // {"steps": {...}, "state": {...}, "confidence": c}: what the intent monitor emits.
  nlohmann::json evidence() const;
  // The zone's centre now, if known.
  std::optional<cv::Point2d> zone_center(const std::string& zone) const;

 private:
  bool at(const std::string& zone, double t) const;
  bool near_any(const std::vector<std::string>& zones, const std::vector<Hand>& hands) const;
  bool apart(const std::string& zone, const std::vector<std::string>& from) const;
  std::vector<std::string> candidates(const std::string& active) const;
  void start(const std::string& step, double t, const std::string& why);
  void complete(std::string step, const std::string& why);
  bool advance(double t);
  void refresh_belief();
  double radius(const std::string& zone) const;
  const StepCues* cues(const std::string& step) const;

  ProgressConfig config_;
  support::TaskModel task_;
  std::set<std::string> writable_;
  WorldView world_;
  std::map<std::string, std::string> status_;
  std::string active_;
  double active_since_ = 0.0, last_near_active_ = 0.0;
  long frames_active_ = 0, frames_near_active_ = 0;
  std::map<std::string, double> in_zone_since_;  // zone -> when a hand entered it (absent: no hand there)
  nlohmann::json state_ = nlohmann::json::object();
  double fit_ = 0.5;  // the last completed step's share of frames with a hand near its cues
  Belief belief_;
  std::string why_;
};

}  // namespace aura::observed_progress
