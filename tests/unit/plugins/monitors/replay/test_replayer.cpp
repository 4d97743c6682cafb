// The replay monitor's scheduling and noise (aura_replay_core), on the hand_layup task.
#include <catch2/catch.hpp>

#include <algorithm>

#include "aura/eval/intent.hpp"
#include "auraplug/replay/replay.hpp"
#include "aura/task/loader.hpp"

using aura::replay::Belief;
using aura::replay::Replayer;
using aura::replay::ReplayConfig;
using nlohmann::json;

namespace {

const aura::support::TaskModel& hand_layup() {
  static const aura::support::TaskModel model = aura::support::TaskModel::from_read_task(
      aura::task::to_read_task_json(aura::task::load_task(std::string(AURA_SOURCE_DIR) + "/tasks/hand_layup")));
  return model;
}

aura::eval::Annotations annotations() {
  return aura::eval::parse_annotations(json::parse(R"({
    "duration": 20.0, "interventions": [],
    "steps": [{"step": "place_cup_on_scale", "start": 0.0, "end": 2.0},
              {"step": "add_resin", "start": 2.0, "end": 4.0},
              {"step": "add_hardener", "start": 4.5, "end": 6.0}],
    "state_keyframes": [{"t": 0.0, "state": {"resin_added": false}}, {"t": 3.0, "state": {"resin_added": true}}]})"),
                                       "annotations.json");
}

std::int64_t ns(double s) { return static_cast<std::int64_t>(s * 1e9 + 0.5); }

// Every belief, taking one per change point at time `step` s.
std::vector<std::pair<double, Belief>> drain(Replayer& r, double until, double step = 0.1) {
  std::vector<std::pair<double, Belief>> out;
  for (int i = 0; i * step <= until + 1e-9; ++i)
    if (auto b = r.take_due(ns(i * step))) out.emplace_back(i * step, std::move(*b));
  return out;
}

}  // namespace

TEST_CASE("replayer: one belief per change point, equal to the scorer's ground truth there") {
  Replayer r(ReplayConfig{}, hand_layup());
  const auto a = annotations();
  r.schedule_annotations(a);
  const auto beliefs = drain(r, 10.0);
  REQUIRE(beliefs.size() == 6);  // 0, 2, 3, 4, 4.5, 6
  const double expected_t[] = {0.0, 2.0, 3.0, 4.0, 4.5, 6.0};
  for (std::size_t i = 0; i < beliefs.size(); ++i) {
    const auto& [t, b] = beliefs[i];
    INFO(i);
    CHECK(t == Approx(expected_t[i]));
    const auto truth = aura::eval::intent_ground_truth(a, b.source_t);
    CHECK(b.steps == truth.steps);
    CHECK(b.current_action == truth.current_action);
    CHECK(b.next_action == truth.next_action);
    CHECK(b.state == truth.state);
    CHECK(b.flipped.empty());
  }
  CHECK(beliefs[3].second.current_action == "idle");  // 4.0: between add_resin and add_hardener
  CHECK(beliefs[3].second.next_action == "add_hardener");
  CHECK(beliefs[2].second.evidence() ==
        json::parse(R"({"steps": {"place_cup_on_scale": "completed", "add_resin": "in_progress",
                                  "add_hardener": "pending"}, "state": {"resin_added": true}})"));
}

TEST_CASE("replayer: beliefs due together are superseded by the newest") {
  Replayer r(ReplayConfig{}, hand_layup());
  r.schedule_annotations(annotations());
  auto b = r.take_due(ns(4.2));  // 0, 2, 3, 4 are all due
  REQUIRE(b);
  CHECK(b->source_t == 4.0);
  CHECK(r.pending() == 2);
  CHECK_FALSE(r.take_due(ns(4.3)));
}

TEST_CASE("replayer: delay shifts every release; jitter keeps them in order and within bounds") {
  ReplayConfig config;
  config.delay_s = 1.5;
  Replayer delayed(config, hand_layup());
  delayed.schedule_annotations(annotations());
  const auto beliefs = drain(delayed, 10.0);
  REQUIRE(beliefs.size() == 6);
  for (const auto& [t, b] : beliefs) CHECK(t == Approx(b.source_t + 1.5));

  config.noise.jitter_s = 0.4;
  config.noise.seed = 3;
  Replayer jittered(config, hand_layup());
  jittered.schedule_annotations(annotations());
  const auto j = drain(jittered, 12.0, 0.01);
  REQUIRE(j.size() >= 4);  // close releases may merge
  bool moved = false;
  double last = -1;
  for (const auto& [t, b] : j) {
    CHECK(t >= b.source_t + 1.1 - 1e-6);
    CHECK(t >= last);
    last = t;
    moved = moved || std::abs(t - (b.source_t + 1.5)) > 0.02;
  }
  CHECK(moved);
}

TEST_CASE("replayer: drop and flip follow their probabilities and the seed alone") {
  // 200 beliefs from events, so the rates can be measured.
  const auto run = [](std::uint64_t seed, double drop, double flip) {
    ReplayConfig config;
    config.from = ReplayConfig::From::events;
    config.noise = {seed, drop, flip, 0.0};
    Replayer r(config, hand_layup());
    for (int i = 0; i < 200; ++i)
      r.schedule_event({{"t", i * 1.0}, {"type", "step_state"},
                        {"steps", {{"add_resin", "completed"}, {"add_hardener", "in_progress"}, {"mix_resin", "pending"}}}});
    std::vector<Belief> out;
    for (int i = 0; i < 200; ++i)
      if (auto b = r.take_due(ns(i * 1.0))) out.push_back(*b);
    return std::make_pair(out, r.dropped());
  };
  const auto [clean, clean_dropped] = run(1, 0.0, 0.0);
  CHECK(clean.size() == 200);
  CHECK(clean_dropped == 0);

  const auto [noisy, dropped] = run(1, 0.25, 0.2);
  CHECK(noisy.size() + dropped == 200);
  CHECK(dropped > 30);
  CHECK(dropped < 70);
  std::size_t flips = 0;
  for (const auto& b : noisy) {
    flips += b.flipped.size();
    for (const auto& step : b.flipped) CHECK(b.steps.at(step) != clean[0].steps.at(step));
  }
  const double rate = static_cast<double>(flips) / (3.0 * static_cast<double>(noisy.size()));
  CHECK(rate > 0.12);
  CHECK(rate < 0.28);

  const auto again = run(1, 0.25, 0.2).first;
  REQUIRE(again.size() == noisy.size());
  for (std::size_t i = 0; i < again.size(); ++i) CHECK(again[i].record(1.0) == noisy[i].record(1.0));
  const auto other = run(2, 0.25, 0.2).first;
  bool differs = other.size() != noisy.size();
  for (std::size_t i = 0; !differs && i < other.size(); ++i) differs = other[i].record(1.0) != noisy[i].record(1.0);
  CHECK(differs);
}

TEST_CASE("replayer: step_state events keep their state, derive current and next action, and refuse bad input") {
  ReplayConfig config;
  config.from = ReplayConfig::From::events;
  Replayer r(config, hand_layup());
  r.schedule_event(json::parse(R"({"t": 1.0, "type": "step_state", "steps": {"start": "completed",
      "place_cup_on_scale": "completed", "add_resin": "in_progress"}, "state": {"resin_added": true}})"));
  r.schedule_event(json::parse(R"({"t": 2.0, "type": "step_state", "steps": {"add_resin": "completed"},
      "state": {"layers_placed": 1}})"));
  auto first = r.take_due(ns(1.0));
  REQUIRE(first);
  CHECK(first->current_action == "add_resin");
  CHECK(first->next_action == "add_hardener");
  auto second = r.take_due(ns(2.0));
  REQUIRE(second);
  CHECK(second->state == json::parse(R"({"resin_added": true, "layers_placed": 1})"));
  CHECK(second->current_action == "idle");

  const auto error = [&](const char* text) {
    try {
      r.schedule_event(json::parse(text));
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("(accepted)");
  };
  CHECK(error(R"({"type": "step_state", "steps": {}})") == "step_state event: /t: expected a time >= 0 (seconds)");
  CHECK(error(R"({"t": 1, "steps": {"mix": "completed"}})") ==
        "step_state event: /steps/mix: \"mix\" is not a step of the task's DAG");
  CHECK(error(R"({"t": 1, "steps": {"add_resin": "done"}})") ==
        "step_state event: /steps/add_resin: found string \"done\", expected completed, in_progress or pending");
  CHECK(error(R"({"t": 1, "steps": {}, "state": {"layers_placed": 9}})") ==
        "step_state event: /state/layers_placed: found integer 9, expected a value in [0.0, 4.0]");
  CHECK(error(R"({"t": 1, "steps": {}, "state": {"resin_added": "yes"}})") ==
        "step_state event: /state/resin_added: found string \"yes\", expected boolean");
}

TEST_CASE("replayer: annotations naming unknown steps or ill-typed variables are refused with their pointers") {
  auto a = annotations();
  a.steps[1].step = "add_resinn";
  a.state_keyframes[1].state = {{"resin_added", 1}, {"glue", true}};
  const auto problems = aura::replay::check_annotations(a, hand_layup(), "ep/annotations.json");
  REQUIRE(problems.size() == 3);
  CHECK(problems[0] == "ep/annotations.json: /steps/1/step: \"add_resinn\" is not a step of the task's DAG");
  CHECK(problems[1] == "ep/annotations.json: /state_keyframes/1/state/glue: unknown state variable \"glue\"");
  CHECK(problems[2] == "ep/annotations.json: /state_keyframes/1/state/resin_added: found integer 1, expected boolean");
}

TEST_CASE("replayer: variables owned by another monitor stay out of its evidence, not out of its belief") {
  json described = aura::task::to_read_task_json(aura::task::load_task(std::string(AURA_SOURCE_DIR) + "/tasks/hand_layup"));
  described["state_schema"]["variables"]["ppe_compliant"]["owners"] = {"imu"};
  described["profile"]["workflow_config"]["monitors"].push_back({{"name", "imu"}, {"plugin", "wrist_imu"}});
  described["profile"]["workflow_config"]["monitors"].push_back({{"name", "truth"}, {"plugin", "replay"}});
  described["profile"]["field_owners"] = {{"mixture_mixed", {"truth"}}, {"consolidated", {"imu"}}};
  const auto model = aura::support::TaskModel::from_read_task(described);
  CHECK(model.variables.at("ppe_compliant").owners == std::vector<std::string>{"imu"});
  CHECK(model.monitor_plugins.at("truth") == "replay");
  CHECK(model.monitor_plugins.at("perception") == "perception");

  ReplayConfig config;
  config.from = ReplayConfig::From::events;
  const std::vector<std::string> written = aura::replay::written_variables(config, model);
  CHECK(written.size() == model.variables.size() - 2);
  CHECK(std::find(written.begin(), written.end(), "ppe_compliant") == written.end());
  CHECK(std::find(written.begin(), written.end(), "consolidated") == written.end());
  CHECK(std::find(written.begin(), written.end(), "mixture_mixed") != written.end());  // a replay instance owns it

  Replayer r(config, model);
  r.schedule_event(json::parse(R"({"t": 1.0, "type": "step_state", "steps": {"start": "completed"},
      "state": {"ppe_compliant": false, "resin_added": true, "mixture_mixed": true}})"));
  const auto belief = r.take_due(ns(1.0));
  REQUIRE(belief);
  CHECK(belief->state.contains("ppe_compliant"));  // intent.jsonl keeps the ground truth
  CHECK(r.evidence(*belief) == json::parse(R"({"steps": {"start": "completed"},
      "state": {"resin_added": true, "mixture_mixed": true}})"));

  // Listing a variable: only those; one owned by another monitor, or unknown, is refused.
  config.variables = std::vector<std::string>{"resin_added"};
  Replayer only(config, model);
  only.schedule_event(json::parse(R"({"t": 1.0, "type": "step_state", "steps": {},
      "state": {"layers_placed": 2, "resin_added": true}})"));
  CHECK(only.evidence(*only.take_due(ns(1.0))) == json::parse(R"({"steps": {}, "state": {"resin_added": true}})"));
  config.variables = std::vector<std::string>{"resin_added", "ppe_compliant"};
  CHECK_THROWS_WITH(Replayer(config, model),
                    "config /variables/1: found \"ppe_compliant\", which is owned by imu (only its owners may write "
                    "it), expected a variable no other monitor owns");
  config.variables = std::vector<std::string>{"resin_ready"};
  CHECK_THROWS_WITH(Replayer(config, model), "config /variables/0: found \"resin_ready\", expected a state variable of the task");
  config.variables = std::vector<std::string>{};
  Replayer none(config, model);
  none.schedule_event(json::parse(R"({"t": 1.0, "type": "step_state", "steps": {}, "state": {"resin_added": true}})"));
  CHECK(none.evidence(*none.take_due(ns(1.0))) == json::parse(R"({"steps": {}})"));
}

TEST_CASE("replay config: variables is read as given") {
  CHECK_FALSE(aura::replay::parse_config(json::object()).variables);
  const ReplayConfig config = aura::replay::parse_config(json::parse(R"({"variables": ["resin_added", "layers_placed"]})"));
  REQUIRE(config.variables);
  CHECK(*config.variables == std::vector<std::string>{"resin_added", "layers_placed"});
}
