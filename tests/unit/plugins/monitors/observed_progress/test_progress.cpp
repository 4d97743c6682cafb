// The observed_progress monitor's inference (aura_observed_progress_core) on synthetic hand
// positions and world snapshots, with the hand_layup task and its profile's config: no
// frame, no twin, no event, only what perception and the hand finder would report.
#include <catch2/catch.hpp>

#include "aura/task/loader.hpp"
#include "auraplug/observed_progress/config.hpp"
#include "auraplug/observed_progress/progress.hpp"

using aura::observed_progress::Hand;
using aura::observed_progress::ProgressConfig;
using aura::observed_progress::ProgressTracker;
using aura::observed_progress::WorldView;
using nlohmann::json;

namespace {

const json& read_task() {
  static const json task =
      aura::task::to_read_task_json(aura::task::load_task(std::string(AURA_SOURCE_DIR) + "/tasks/hand_layup"));
  return task;
}

const aura::support::TaskModel& hand_layup() {
  static const aura::support::TaskModel model = aura::support::TaskModel::from_read_task(read_task());
  return model;
}

json scene_objects() {
  json out = json::object();
  for (const auto& o : read_task()["scene"]["objects"]) out[o["id"].get<std::string>()] = o;
  return out;
}

json profile_config() {
  for (const auto& m : read_task()["profile"]["workflow_config"]["monitors"])
    if (m["plugin"] == "observed_progress") return m["config"];
  FAIL("hand_layup's profile has no observed_progress monitor");
  return {};
}

ProgressConfig config(json edit = json::object()) {
  json c = profile_config();
  c.merge_patch(edit);
  return aura::observed_progress::parse_config(c, hand_layup(), scene_objects());
}

std::set<std::string> all_variables() {
  std::set<std::string> out;
  for (const auto& [id, v] : hand_layup().variables) out.insert(id);
  return out;
}

Hand at(double x, double y) {
  Hand h;
  h.position = h.tip = {x, y};
  return h;
}

const Hand kRest = at(222, 334), kRest2 = at(326, 334);
const Hand kCup = at(250, 238), kSheets = at(352, 316), kMold = at(274, 294), kBrushes = at(198, 326);

// Frames every 0.1 s from t0 (inclusive) to t1 (exclusive) with these hands.
double play(ProgressTracker& tracker, double t0, double t1, std::vector<Hand> hands) {
  for (int i = 0; t0 + i * 0.1 < t1 - 1e-9; ++i) tracker.update(t0 + i * 0.1, hands);
  return t1;
}

WorldView world(const std::string& resin_at, cv::Point2d resin_px) {
  WorldView w;
  w.locations = {{"resin_bottle", resin_at}, {"hardener_bottle", "storage_area"}};
  w.centroids = {{"resin_bottle", resin_px}, {"hardener_bottle", {452, 106}}};
  return w;
}

std::string status(const ProgressTracker& t, const std::string& step) { return t.belief().steps.at(step); }

}  // namespace

TEST_CASE("a hand dwelling at the cup starts the first step; the prior keeps it going until enough time has passed") {
  ProgressTracker t(config(), hand_layup(), all_variables());
  t.set_world(world("storage_area", {442, 150}));
  double now = play(t, 0.0, 1.0, {kRest, kRest2});
  CHECK(status(t, "start") == "completed");  // no cues: completes with its (no) dependencies
  CHECK(status(t, "place_cup_on_scale") == "pending");
  CHECK(t.belief().next_action == "place_cup_on_scale");
  now = play(t, now, now + 0.4, {kCup, kRest2});
  CHECK(status(t, "place_cup_on_scale") == "pending");  // 0.4 s < dwell_s
  now = play(t, now, now + 0.3, {kCup, kRest2});
  CHECK(status(t, "place_cup_on_scale") == "in_progress");
  CHECK(t.belief().current_action == "place_cup_on_scale");
  CHECK(t.belief().state["current_action"] == "place_cup_on_scale");
  CHECK(t.belief().next_action == "add_resin");
  // The hand leaves after 1 s: less than half the 6 s expected, so the step goes on.
  now = play(t, now, now + 1.5, {kRest, kRest2});
  CHECK(status(t, "place_cup_on_scale") == "in_progress");
  now = play(t, now, now + 2.0, {kRest, kRest2});  // now 3 s in and 0.5 s away: done
  CHECK(status(t, "place_cup_on_scale") == "completed");
  CHECK(t.belief().current_action == "idle");
  CHECK(t.belief().state["current_action"] == "none");
  CHECK(t.belief().state["predicted_next_action"] == "add_resin");
  const double c = t.belief().state["predicted_next_action_confidence"];
  CHECK(c > 0.0);
  CHECK(c < 1.0);  // the hand was near the cup for only part of the step
}

TEST_CASE("the resin bottle's zone follows perception: a hand there starts add_resin only where the bottle is") {
  ProgressTracker t(config(), hand_layup(), all_variables());
  t.set_world(world("storage_area", {442, 150}));
  double now = play(t, 0.0, 0.5, {kRest, kRest2});
  now = play(t, now, now + 6.5, {kCup, kRest2});
  now = play(t, now, now + 1.0, {kRest, kRest2});
  REQUIRE(status(t, "place_cup_on_scale") == "completed");
  CHECK(t.belief().state["resin_bottle_location"] == "storage_area");
  // A hand where the robot will put the bottle: nothing is there yet.
  const Hand resin_workplace = at(194, 252);
  now = play(t, now, now + 2.0, {resin_workplace, kRest2});
  CHECK(status(t, "add_resin") == "pending");
  // Perception now reports the bottle on the workplace, under the hand.
  t.set_world(world("workplace", {194, 252}));
  now = play(t, now, now + 0.7, {resin_workplace, kRest2});
  CHECK(status(t, "add_resin") == "in_progress");
  CHECK(t.belief().state["resin_bottle_location"] == "workplace");
  CHECK_FALSE(t.belief().state.contains("resin_added"));
  now = play(t, now, now + 3.0, {kCup, kRest2});
  now = play(t, now, now + 1.0, {resin_workplace, kRest2});
  now = play(t, now, now + 1.0, {kRest, kRest2});
  CHECK(status(t, "add_resin") == "completed");
  CHECK(t.belief().state["resin_added"] == true);  // the step's `sets`
  const json e = t.evidence();
  CHECK(e["steps"].size() == hand_layup().steps.size());
  CHECK(e["state"]["resin_added"] == true);
  CHECK(e["confidence"].get<double>() >= 0.3);
}

TEST_CASE("same place, next step: the expected duration decides; a move elsewhere decides at once") {
  ProgressTracker t(config(), hand_layup(), all_variables());
  WorldView w = world("workplace", {194, 252});
  w.locations["hardener_bottle"] = "workplace";
  w.centroids["hardener_bottle"] = {221, 256};
  t.set_world(w);
  double now = play(t, 0.0, 0.5, {kRest, kRest2});
  now = play(t, now, now + 6.5, {kCup, kRest2});  // place_cup_on_scale
  now = play(t, now, now + 1.0, {kRest, kRest2});
  now = play(t, now, now + 8.0, {at(194, 252), kRest2});  // add_resin
  now = play(t, now, now + 1.0, {kRest, kRest2});
  now = play(t, now, now + 7.0, {at(221, 256), kRest2});  // add_hardener
  now = play(t, now, now + 1.0, {kRest, kRest2});
  REQUIRE(status(t, "add_hardener") == "completed");
  // weigh_mixture (4 s) and mix_resin (10 s) happen at the scale, where the cup stands.
  const double weigh_start = now;
  now = play(t, now, now + 3.0, {kCup, kRest2});
  CHECK(status(t, "weigh_mixture") == "in_progress");
  CHECK(status(t, "mix_resin") == "pending");
  now = play(t, now, weigh_start + 4.8, {kCup, kRest2});
  CHECK(status(t, "weigh_mixture") == "completed");
  CHECK(status(t, "mix_resin") == "in_progress");
  CHECK(t.belief().why.find("expected") != std::string::npos);
  // Half of mix_resin's 10 s on, the hand goes to the sheets: a different place, next step.
  now = play(t, now, now + 5.0, {kCup, kRest2});
  now = play(t, now, now + 0.7, {kRest, kSheets});
  CHECK(status(t, "mix_resin") == "completed");
  CHECK(status(t, "place_sheet_1") == "in_progress");
  CHECK(t.belief().why.find("moved on to fiberglass_sheets") != std::string::npos);
  CHECK(t.belief().state["mixture_mixed"] == true);
}

TEST_CASE("the world's completions are adopted, done_when waits for the bottle, and the last step follows") {
  ProgressTracker t(config(), hand_layup(), all_variables());
  WorldView w = world("workplace", {194, 252});
  for (const auto& s : hand_layup().steps)
    if (s.id != "return_hardener_bottle" && s.id != "return_resin_bottle" && s.id != "task_complete")
      w.steps[s.id] = "completed";  // as a robot skill's effects (consolidate_laminate) report
  w.locations["hardener_bottle"] = "workplace";
  w.centroids["hardener_bottle"] = {221, 256};
  t.set_world(w);
  double now = play(t, 0.0, 1.0, {kRest, kRest2});
  CHECK(status(t, "consolidate_laminate") == "completed");
  CHECK(t.belief().state["consolidated"] == true);
  CHECK(t.belief().state["layers_resined"] == 4);
  // The person takes the hardener and carries it off: the step lasts until it is in storage.
  now = play(t, now, now + 0.7, {at(221, 256), kRest2});
  CHECK(status(t, "return_hardener_bottle") == "in_progress");
  now = play(t, now, now + 5.0, {kRest, kRest2});
  CHECK(status(t, "return_hardener_bottle") == "in_progress");  // done_when: no completion by leaving
  w.locations["hardener_bottle"] = "storage_area";
  w.centroids["hardener_bottle"] = {452, 106};
  t.set_world(w);
  now = play(t, now, now + 0.2, {kRest, kRest2});
  CHECK(status(t, "return_hardener_bottle") == "completed");
  CHECK(status(t, "task_complete") == "pending");
  w.steps["return_resin_bottle"] = "completed";  // the robot's return_resin_to_storage
  t.set_world(w);
  play(t, now, now + 0.3, {kRest, kRest2});
  CHECK(status(t, "task_complete") == "completed");
  CHECK(t.belief().next_action == "none");
}

TEST_CASE("variables another monitor owns are not written") {
  auto writable = all_variables();
  writable.erase("resin_added");
  writable.erase("predicted_next_action_confidence");
  ProgressTracker t(config(), hand_layup(), writable);
  t.set_world(world("workplace", {194, 252}));
  double now = play(t, 0.0, 7.0, {kCup, kRest2});
  now = play(t, now, now + 1.0, {kRest, kRest2});
  now = play(t, now, now + 8.0, {at(194, 252), kRest2});
  play(t, now, now + 1.0, {kRest, kRest2});
  REQUIRE(status(t, "add_resin") == "completed");
  CHECK_FALSE(t.evidence()["state"].contains("resin_added"));
  CHECK_FALSE(t.evidence()["state"].contains("predicted_next_action_confidence"));
  CHECK(t.evidence()["state"].contains("predicted_next_action"));
}

TEST_CASE("a config that does not fit the task is refused with the field") {
  using Catch::Contains;
  CHECK_THROWS_WITH(config({{"steps", {{"mix_resinn", {{"cues", {"mixing_cup"}}}}}}}),
                    Contains("/steps/mix_resinn: unknown step"));
  CHECK_THROWS_WITH(config({{"steps", {{"add_resin", {{"cues", {"resin_botle"}}}}}}}),
                    Contains("/steps/add_resin/cues/0: \"resin_botle\" is neither a zone"));
  CHECK_THROWS_WITH(config({{"steps", {{"add_resin", {{"sets", {{"resin_added", "yes"}}}}}}}}),
                    Contains("/steps/add_resin/sets/resin_added: found string"));
  CHECK_THROWS_WITH(config({{"steps", {{"add_resin", {{"done_when", {{"bottle", "workplace"}}}}}}}}),
                    Contains("/steps/add_resin/done_when/bottle: not an object"));
  CHECK_THROWS_WITH(config({{"locations", {{"resin_bottle_location", "kettle"}}}}),
                    Contains("/locations/resin_bottle_location"));
}

TEST_CASE("WorldView reads perception's visible centroids, the objects' locations and the steps") {
  const json snapshot = json::parse(R"({
    "objects": {"resin_bottle": {"class": "bottle", "location": "workplace"}},
    "steps": {"add_resin": "in_progress"},
    "extensions": {"x-perception": {"objects": {
      "resin_bottle": {"centroid": [194.2, 251.9], "visible": true},
      "hardener_bottle": {"centroid": [10, 10], "visible": false}}}}})");
  const WorldView w = WorldView::from_snapshot(snapshot);
  REQUIRE(w.centroids.count("resin_bottle") == 1);
  CHECK(w.centroids.at("resin_bottle").x == Approx(194.2));
  CHECK(w.centroids.count("hardener_bottle") == 0);  // not visible: the config's centre stands
  CHECK(w.locations.at("resin_bottle") == "workplace");
  CHECK(w.steps.at("add_resin") == "in_progress");
  CHECK(WorldView::from_snapshot(json::array()).steps.empty());
}
