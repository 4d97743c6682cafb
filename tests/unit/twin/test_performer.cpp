// The performer: DAG order, step_state events, the missing-object policies, the closed loop
// with the robot, the expert track, determinism under a seed.
#include <catch2/catch.hpp>

#include <set>
#include <string>

#include "aura/eval/track.hpp"
#include "aura/twin/twin.hpp"
#include "twin_fixture.hpp"

using aura::twin::RobotMode;
using aura::twin::Twin;
using aura::twin::TwinOptions;

namespace {

TwinOptions options(RobotMode robot, std::uint64_t seed = 7, double fps = 2.0) {
  TwinOptions o;
  o.robot = robot;
  o.seed = seed;
  o.fps = fps;
  return o;
}

const aura::twin::ObjectState& object(const Twin& twin, const std::string& id) {
  for (const auto& o : twin.scene().objects)
    if (o.id == id) return o;
  FAIL("no object " << id);
  throw 0;
}

// Runs to the end, collecting every event.
std::vector<nlohmann::json> run(Twin& twin, std::size_t max_ticks = 20000) {
  std::vector<nlohmann::json> events;
  while (!twin.finished() && twin.ticks() < max_ticks)
    for (auto& e : twin.advance()) events.push_back(std::move(e));
  return events;
}

double first_time(const std::vector<nlohmann::json>& events, const std::string& step, const std::string& status) {
  for (const auto& e : events)
    if (e["type"] == "step_state" && e["steps"][step] == status) return e["t"];
  return -1;
}

}  // namespace

TEST_CASE("step_state events carry every DAG step and every state variable, in DAG order") {
  const auto& task = aura::test::hand_layup();
  Twin twin(task, aura::test::hand_layup_script(), options(RobotMode::expert));
  const auto events = run(twin);
  REQUIRE(twin.finished());
  REQUIRE(!events.empty());
  const auto& first = events.front();
  CHECK(first["type"] == "step_state");
  CHECK(first["steps"].size() == task.dag.nodes.size());
  CHECK(first["state"].size() == task.state.variables.size());
  CHECK(first["steps"]["start"] == "completed");
  // Dependencies hold: a step starts only after every step it depends on completed.
  for (const auto& node : task.dag.nodes) {
    const double started = first_time(events, node.id, "in_progress");
    for (const auto& dep : node.depends_on)
      if (started >= 0) CHECK(first_time(events, dep, "completed") <= started);
  }
  CHECK(events.back()["steps"]["task_complete"] == "completed");
  CHECK(events.back()["state"]["layers_resined"] == 4);
  CHECK(events.back()["state"]["consolidated"] == true);
}

TEST_CASE("the expert track holds the script's four interventions, each a real program run") {
  Twin twin(aura::test::hand_layup(), aura::test::hand_layup_script(), options(RobotMode::expert));
  run(twin);
  const auto annotations = twin.annotations();
  const auto parsed = aura::eval::parse_annotations(annotations, "twin");
  REQUIRE(parsed.interventions.size() == 4);
  const std::vector<std::string> skills{"move_resin_to_workplace", "move_hardener_to_workplace",
                                        "consolidate_with_roller_force", "return_resin_to_storage"};
  for (std::size_t i = 0; i < 4; ++i) {
    CHECK(parsed.interventions[i].skill == skills[i]);
    CHECK(parsed.interventions[i].length() > 5.0);
  }
  CHECK(aura::eval::validate_ground_truth(parsed.track(), "twin").empty());
  CHECK(parsed.steps.size() >= 15);
  // The robot brought both bottles (the human never fetched) and put the resin back.
  CHECK(object(twin, "resin_bottle").location == "storage_area");
  CHECK(object(twin, "hardener_bottle").location == "storage_area");  // the human's return
}

TEST_CASE("with no robot the human fetches a missing bottle after the script's timeout") {
  const auto& script = aura::test::hand_layup_script();
  Twin twin(aura::test::hand_layup(), script, options(RobotMode::none));
  const auto events = run(twin);
  REQUIRE(twin.finished());
  const double ready = first_time(events, "place_cup_on_scale", "completed");
  const double started = first_time(events, "add_resin", "in_progress");
  // after_s of waiting, then a fetch of fetch_s.
  CHECK(started == Approx(ready + script.missing.after_s + script.missing.fetch_s).margin(1.01));
  // Robot steps fall back to the human after fallback_after_s.
  const double resined = first_time(events, "apply_resin_4", "completed");
  CHECK(first_time(events, "consolidate_laminate", "in_progress") ==
        Approx(resined + *script.step("consolidate_laminate")->fallback_after_s).margin(1.01));
  CHECK(object(twin, "resin_bottle").location == "storage_area");
}

TEST_CASE("closed loop: when the host's robot brings the resin, the human waits for it and uses it") {
  const auto& task = aura::test::hand_layup();
  Twin twin(task, aura::test::hand_layup_script(), options(RobotMode::follow));
  std::vector<nlohmann::json> events;
  bool started = false;
  bool saw_robot_carry = false;
  while (twin.ticks() < 400 && !(started && object(twin, "resin_bottle").location == "workplace")) {
    for (auto& e : twin.advance()) events.push_back(e);
    if (!started && first_time(events, "place_cup_on_scale", "completed") >= 0) {
      twin.robot_started("move_resin_to_workplace", nlohmann::json::object(), twin.t());
      started = true;
    }
    if (object(twin, "resin_bottle").location == "robot") saw_robot_carry = true;
  }
  CHECK(saw_robot_carry);
  REQUIRE(object(twin, "resin_bottle").location == "workplace");
  // The human never went for it: add_resin had not started while the robot carried it.
  const double delivered = twin.t();
  const double add = first_time(events, "add_resin", "in_progress");
  CHECK((add < 0 || add >= delivered - 1e-9));
}

TEST_CASE("a stopped robot run leaves the human to fetch the bottle") {
  Twin twin(aura::test::hand_layup(), aura::test::hand_layup_script(), options(RobotMode::follow));
  std::vector<nlohmann::json> events;
  while (first_time(events, "place_cup_on_scale", "completed") < 0)
    for (auto& e : twin.advance()) events.push_back(e);
  twin.robot_started("move_resin_to_workplace", nlohmann::json::object(), twin.t());
  for (int i = 0; i < 4; ++i) twin.advance();
  twin.robot_stopped(twin.t());
  while (first_time(events, "add_resin", "in_progress") < 0 && twin.ticks() < 400)
    for (auto& e : twin.advance()) events.push_back(e);
  CHECK(first_time(events, "add_resin", "in_progress") > 0);
  CHECK(object(twin, "resin_bottle").location == "workplace");
}

TEST_CASE("a robot stopped with the bottle in its gripper hands it over after the missing rule's wait") {
  const auto& script = aura::test::hand_layup_script();
  Twin twin(aura::test::hand_layup(), script, options(RobotMode::follow));
  std::vector<nlohmann::json> events;
  while (first_time(events, "place_cup_on_scale", "completed") < 0)
    for (auto& e : twin.advance()) events.push_back(e);
  twin.robot_started("move_resin_to_workplace", nlohmann::json::object(), twin.t());
  while (object(twin, "resin_bottle").location != "robot" && twin.ticks() < 400)
    for (auto& e : twin.advance()) events.push_back(e);
  REQUIRE(object(twin, "resin_bottle").location == "robot");
  const double stopped = twin.t();
  twin.robot_stopped(stopped);  // a protective stop: the gripper stays closed on the bottle
  while (first_time(events, "add_resin", "in_progress") < 0 && twin.ticks() < 400)
    for (auto& e : twin.advance()) events.push_back(e);
  const double started = first_time(events, "add_resin", "in_progress");
  REQUIRE(started > 0);
  // The person waited after_s for the stopped robot, then took the bottle (fetch_s).
  CHECK(started >= stopped + script.missing.after_s + script.missing.fetch_s - 1.01);
  CHECK(object(twin, "resin_bottle").location == "workplace");
  for (int i = 0; i < 4; ++i) twin.advance();
  CHECK(object(twin, "resin_bottle").location != "robot");  // the arm does not take it back
}

TEST_CASE("a scenario that cannot finish ends with an error naming where the person is stuck") {
  auto doc = aura::test::hand_layup_script_json();
  doc["missing"] = {{"policy", "wait"}, {"after_s", 3}, {"fetch_s", 4}};
  doc["stall_s"] = 30;
  const auto script = aura::twin::parse_script(doc, "twin.json", aura::test::hand_layup());
  Twin twin(aura::test::hand_layup(), script, options(RobotMode::none));
  std::string error;
  try {
    for (int i = 0; i < 2000; ++i) twin.advance();
  } catch (const std::runtime_error& e) {
    error = e.what();
  }
  CHECK(error == "twin: the person made no progress for 30.0 s (twin.json stall_s 30.0): step 'add_resin' waits "
                 "for resin_bottle (at storage_area)");
  CHECK(twin.t() < 60.0);
}

TEST_CASE("the same seed gives the same run; another seed other step durations") {
  const auto& task = aura::test::hand_layup();
  Twin a(task, aura::test::hand_layup_script(), options(RobotMode::expert, 7));
  Twin b(task, aura::test::hand_layup_script(), options(RobotMode::expert, 7));
  Twin c(task, aura::test::hand_layup_script(), options(RobotMode::expert, 8));
  const auto ea = run(a), eb = run(b), ec = run(c);
  CHECK(nlohmann::json(ea) == nlohmann::json(eb));
  CHECK(a.annotations() == b.annotations());
  CHECK(a.annotations()["steps"] != c.annotations()["steps"]);
}

TEST_CASE("the ask policy asks once in words, then fetches") {
  auto doc = aura::test::hand_layup_script_json();
  doc["missing"] = {{"policy", "ask"}, {"after_s", 3}, {"fetch_s", 4}, {"ask_text", "Please bring the {object}."}};
  const auto script = aura::twin::parse_script(doc, "twin.json", aura::test::hand_layup());
  Twin twin(aura::test::hand_layup(), script, options(RobotMode::none));
  std::vector<nlohmann::json> utterances;
  for (int i = 0; i < 200; ++i)
    for (auto& e : twin.advance())
      if (e["type"] == "utterance") utterances.push_back(e);
  REQUIRE(utterances.size() >= 1);
  CHECK(utterances[0]["text"] == "Please bring the resin bottle.");
  CHECK(object(twin, "resin_bottle").location == "workplace");
}

TEST_CASE("a seeded initiative: the human brings the hardener along, and the expert does not") {
  const auto& task = aura::test::hand_layup();
  // twin.json: probability 0.3 before place_cup_on_scale; seed 3 draws it, seed 7 does not.
  Twin habit(task, aura::test::hand_layup_script(), options(RobotMode::expert, 3));
  const auto events = run(habit);
  CHECK(first_time(events, "place_cup_on_scale", "in_progress") >= 5.0);  // after the 6 s carry
  const auto skills = habit.annotations()["interventions"];
  REQUIRE(skills.size() == 3);
  for (const auto& e : skills) CHECK(e["skill"] != "move_hardener_to_workplace");
  Twin plain(task, aura::test::hand_layup_script(), options(RobotMode::expert, 7));
  run(plain);
  CHECK(plain.annotations()["interventions"].size() == 4);
  // Follow mode drops it from the expert track the same way.
  Twin follow(task, aura::test::hand_layup_script(), options(RobotMode::none, 3));
  run(follow);
  const auto follow_track = follow.annotations();
  for (const auto& e : follow_track["interventions"]) CHECK(e["skill"] != "move_hardener_to_workplace");
}

TEST_CASE("an intervention of a template skill runs with the script's parameters") {
  auto doc = aura::test::hand_layup_script_json();
  doc["interventions"] = {{{"skill", "move_to_position"}, {"step", "place_cup_on_scale"}, {"at", "start"},
                           {"parameters", {{"position", "mold_above"}}}}};
  const auto script = aura::twin::parse_script(doc, "twin.json", aura::test::hand_layup());
  Twin twin(aura::test::hand_layup(), script, options(RobotMode::expert));
  for (int i = 0; i < 40; ++i) twin.advance();
  const auto track = twin.annotations()["interventions"];
  REQUIRE(track.size() == 1);
  CHECK(track[0]["skill"] == "move_to_position");
  CHECK(track[0]["end"].get<double>() > track[0]["start"].get<double>());
  // The arm went to mold_above (base angle 0, shoulder -1.3).
  CHECK(twin.scene().joints[1] == Approx(-1.3).margin(0.01));
}

TEST_CASE("emit_poses: object_poses events when something moved, for the sim_poses monitor") {
  auto doc = aura::test::hand_layup_script_json();
  doc["emit_poses"] = true;
  const auto script = aura::twin::parse_script(doc, "twin.json", aura::test::hand_layup());
  Twin twin(aura::test::hand_layup(), script, options(RobotMode::expert));
  std::vector<nlohmann::json> poses;
  for (int i = 0; i < 80; ++i)
    for (auto& e : twin.advance())
      if (e["type"] == "object_poses") poses.push_back(e);
  REQUIRE(poses.size() > 2);
  CHECK(poses[0]["t"] == 0.0);
  CHECK(poses[0]["poses"].size() == aura::test::hand_layup().scene.objects.size());
  CHECK(poses[0]["poses"]["resin_bottle"]["position"][0] == Approx(-0.179));
  // Not every tick: only while something moves (80 ticks, the resin carried in ~10 s of them).
  CHECK(poses.size() < 80);
  Twin quiet(aura::test::hand_layup(), aura::test::hand_layup_script(), options(RobotMode::expert));
  for (int i = 0; i < 80; ++i)
    for (auto& e : quiet.advance()) CHECK(e["type"] != "object_poses");
}

// Tea's script opens the kettle's lid (approach_kettle) and fills it (fill_kettle); the
// expert robot's close_lid_and_switch_on_kettle closes it and switches it on. Each change is
// one object_attributes event with every tracked attribute; nothing else emits one.
TEST_CASE("the performer changes object attributes as the person acts and the robot's skills take effect") {
  const auto& tea = aura::test::tea_preparation();
  const auto script = aura::twin::parse_script(aura::test::tea_script_json(), "twin.json", tea);
  Twin twin(tea, script, options(RobotMode::expert));
  CHECK(twin.attributes() == nlohmann::json{{"kettle", {{"filled", false}, {"lid", "closed"}, {"power", "off"}}}});
  const auto events = run(twin);
  REQUIRE(twin.finished());
  std::vector<nlohmann::json> changes;
  for (const auto& e : events)
    if (e["type"] == "object_attributes") changes.push_back(e);
  REQUIRE(changes.size() == 4);
  CHECK(changes[0]["t"] == 0.0);
  CHECK(changes[1]["attributes"]["kettle"] == nlohmann::json{{"filled", false}, {"lid", "open"}, {"power", "off"}});
  CHECK(changes[1]["t"] == first_time(events, "approach_kettle", "completed"));
  CHECK(changes[2]["attributes"]["kettle"] == nlohmann::json{{"filled", true}, {"lid", "open"}, {"power", "off"}});
  CHECK(changes[2]["t"] == first_time(events, "fill_kettle", "completed"));
  CHECK(changes[3]["attributes"]["kettle"] == nlohmann::json{{"filled", true}, {"lid", "closed"}, {"power", "on"}});
  CHECK(changes[3]["t"] == first_time(events, "boil_water", "completed"));  // the robot's run succeeded

  // Without emit_attributes the twin keeps them but says nothing.
  auto quiet = aura::test::tea_script_json();
  quiet["emit_attributes"] = false;
  Twin silent(tea, aura::twin::parse_script(quiet, "twin.json", tea), options(RobotMode::expert));
  for (const auto& e : run(silent)) CHECK(e["type"] != "object_attributes");
  CHECK(silent.attributes()["kettle"]["lid"] == "closed");
}

// cuboid_sorting's rearrangement is a done_when step: the person sorts red_cuboid_2, then
// the step stays in progress until every cuboid is in its zone. The expert robot sorts the
// other four; with no robot the person sorts them one by one after fallback_after_s.
TEST_CASE("a done_when step completes when every object is at its region, whoever put it there") {
  const auto& task = aura::test::cuboid_sorting();
  const auto script = aura::twin::load_script(task);
  const auto* rearrange = script.step("rearrange_cuboids");
  REQUIRE(rearrange);
  REQUIRE(rearrange->done_when.size() == 5);
  auto zone_of = [](const std::string& id) { return id.substr(0, id.find('_')) + "_zone"; };

  Twin expert(task, script, options(RobotMode::expert));
  const auto events = run(expert);
  REQUIRE(expert.finished());
  for (const auto& o : expert.scene().objects) CHECK(o.location == zone_of(o.id));
  const auto track = expert.annotations()["interventions"];
  REQUIRE(track.size() == 4);  // red_cuboid_2 was the person's
  std::set<std::string> moved;
  for (const auto& iv : track) {
    CHECK(iv["skill"] == "pick_and_place_item");
    REQUIRE(iv.contains("parameters"));  // the expert's arguments go into the annotations
    const std::string item = iv["parameters"]["item"];
    CHECK(iv["parameters"]["destination"] == zone_of(item));
    moved.insert(item);
  }
  CHECK_FALSE(moved.count("red_cuboid_2"));  // the person sorted it
  CHECK(moved == std::set<std::string>{"red_cuboid_1", "blue_cuboid_1", "blue_cuboid_2", "green_cuboid_1"});
  const double done = first_time(events, "rearrange_cuboids", "completed");
  CHECK(done > track.back()["start"].get<double>());  // not before the robot's last run
  CHECK(expert.state()["goal_reached"] == true);
  bool poses = false;
  for (const auto& e : events) poses = poses || e["type"] == "object_poses";
  CHECK(poses);

  Twin alone(task, script, options(RobotMode::none));
  const auto solo = run(alone);
  REQUIRE(alone.finished());
  for (const auto& o : alone.scene().objects) CHECK(o.location == zone_of(o.id));
  // Nobody helped: the person waited fallback_after_s before sorting the rest.
  CHECK(first_time(solo, "rearrange_cuboids", "completed") > done);
  CHECK(alone.annotations()["interventions"].size() == 4);
}
