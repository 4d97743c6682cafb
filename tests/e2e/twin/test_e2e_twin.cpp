// The main job through the workspace twin, end to end (run_task, real plugins): the
// hand-layup run fires the four interventions of paper §5.4; switching perception off
// lowers the A-Score against the twin's expert track; an offline run of the shipped episode
// writes the same decisions.jsonl twice; tea preparation fires its six interventions;
// cuboid sorting is decided by a model over real HTTP and replays from the model cache, and
// without a model its planner sorts every cuboid (A-Score pinned).
// Low frame rates keep it to seconds.
#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>
#include <regex>
#include <cstdio>
#include <sstream>
#include <vector>

#include <nlohmann/json.hpp>

#include "aura/host/host_run.hpp"
#include "fake_openai_server.hpp"
#include "temp_dir.hpp"

namespace fs = std::filesystem;

namespace {

const fs::path kTask = fs::path(AURA_SOURCE_DIR) / "tasks/hand_layup";

struct Outcome {
  int rc = -1;
  std::string out, err;
  nlohmann::json summary;
  double a_score = -1;
};

aura::host::HostRunOptions base(const fs::path& out, std::vector<std::string> overrides = {}) {
  aura::host::HostRunOptions o;
  o.task_dir = kTask;
  o.overrides = std::move(overrides);
  o.plugin_paths = {fs::path(AURA_BINARY_DIR) / "lib/aura/plugins"};
  o.run.out_dir = out;
  return o;
}

Outcome run(const aura::host::HostRunOptions& o) {
  Outcome r;
  std::ostringstream out, err;
  r.rc = aura::host::run_task(o, out, err);
  r.out = out.str();
  r.err = err.str();
  std::ifstream summary(*o.run.out_dir / "summary.json");
  if (summary) r.summary = nlohmann::json::parse(summary);
  std::smatch m;
  if (std::regex_search(r.out, m, std::regex("A-Score vs [^:]*: ([0-9.]+)"))) r.a_score = std::stod(m[1]);
  return r;
}

// The default run's configuration on a 2 fps twin, not paced, with the oracle's intent
// (--intent oracle: the replay monitor on the twin's step states): these cases test what
// the robot does under perfect intent.
Outcome twin_run(const fs::path& out, std::vector<std::string> overrides = {}, const std::string& spec = "twin:fps=2") {
  auto o = base(out, std::move(overrides));
  o.intent = "oracle";
  std::ostringstream said;
  aura::host::use_default_run(o, 0.0, said);
  CHECK(said.str().find("intent: oracle (the replay monitor") != std::string::npos);
  o.run.source = spec;
  return run(o);
}

std::vector<std::string> succeeded_skills(const nlohmann::json& summary) {
  std::vector<std::string> out;
  for (const auto& s : summary["skills"])
    if (s["state"] == "succeeded") out.push_back(s["skill"]);
  return out;
}

std::string read(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace

TEST_CASE("hand layup on the twin fires the four interventions of §5.4") {
  aura::test::TempDir dir;
  const Outcome full = twin_run(dir.path() / "full");
  INFO(full.out << full.err);
  REQUIRE(full.rc == 0);
  CHECK(full.summary["stopped_by"] == "terminal");
  CHECK(succeeded_skills(full.summary) ==
        std::vector<std::string>{"move_resin_to_workplace", "move_hardener_to_workplace",
                                 "consolidate_with_roller_force", "return_resin_to_storage"});
  CHECK(full.a_score > 0.5);
  CHECK(fs::exists(dir.path() / "full" / "timeline.png"));
  CHECK(fs::exists(dir.path() / "full" / "annotations.json"));
  // The ground truth reached the world model only as the replay monitor's evidence.
  const std::string evidence = read(dir.path() / "full" / "evidence.jsonl");
  CHECK(evidence.find("step_state") == std::string::npos);
  CHECK(evidence.find("\"source\":\"replay\"") != std::string::npos);
}

// The README's default run (10 fps, unpaced) under each intent source, its figures pinned:
// offline runs on media time are deterministic, so the printed A-Score is exact.
// perception: the observed_progress monitor infers the steps from the frames (hands by
// colour, perception's bottle positions, dwell, the DAG's expected durations); no ground
// truth reaches it. oracle: the replay monitor copies the twin's step states (Table 5's
// "ground truth, skip intent monitor").
TEST_CASE("the default run takes intent from the frames, completes the procedure, and its A-Score is pinned beside the oracle's") {
  aura::test::TempDir dir;
  struct Case {
    std::string intent, banner, source, score;
  };
  const std::vector<std::string> four{"move_resin_to_workplace", "move_hardener_to_workplace",
                                      "consolidate_with_roller_force", "return_resin_to_storage"};
  const std::string perception_banner = "intent: perception (the observed_progress monitor";
  const std::string oracle_banner = "intent: oracle (the replay monitor";
  // Seed 3 draws the operator's initiative (the hardener brought along): three interventions.
  for (const Case& c : {Case{"", perception_banner, "twin", "0.860"}, Case{"oracle", oracle_banner, "twin", "0.887"},
                        Case{"", perception_banner, "twin:seed=3", "0.940"},
                        Case{"oracle", oracle_banner, "twin:seed=3", "0.952"}}) {
    INFO("--intent " << (c.intent.empty() ? "(default)" : c.intent) << ", source " << c.source);
    const fs::path out = dir.path() / ((c.intent.empty() ? "perception_" : "oracle_") + c.source.substr(c.source.size() - 1));
    auto o = base(out);
    o.intent = c.intent;
    std::ostringstream said;
    aura::host::use_default_run(o, 0.0, said);
    CHECK(said.str().find(c.banner) != std::string::npos);
    o.run.source = c.source;
    const Outcome r = run(o);
    INFO(r.out << r.err);
    REQUIRE(r.rc == 0);
    CHECK(r.summary["stopped_by"] == "terminal");
    CHECK(r.summary["intent_source"] == (c.intent.empty() ? "perception" : "oracle"));
    CHECK(r.out.find("  intent:    " + r.summary["intent_source"].get<std::string>()) != std::string::npos);
    if (c.source == "twin") CHECK(succeeded_skills(r.summary) == four);
    else CHECK(succeeded_skills(r.summary) == std::vector<std::string>{four[0], four[2], four[3]});
    CHECK(r.out.find("A-Score vs the twin's expert track: " + c.score) != std::string::npos);
    const std::string evidence = read(out / "evidence.jsonl");
    const bool perception = c.intent.empty();
    CHECK((evidence.find("\"source\":\"observed_progress\"") != std::string::npos) == perception);
    CHECK((evidence.find("\"source\":\"replay\"") != std::string::npos) == !perception);
    if (!perception) continue;
    // Every step of the DAG completed in the monitor's last belief.
    std::ifstream intent(out / "intent.jsonl");
    nlohmann::json last;
    for (std::string line; std::getline(intent, line);) last = nlohmann::json::parse(line);
    REQUIRE(last.contains("steps"));
    for (const auto& [step, status] : last["steps"].items()) CHECK(status == "completed");
    CHECK(last["steps"].size() == 18);
  }
}

TEST_CASE("two runs on the twin write the same decisions, evidence and track") {
  aura::test::TempDir dir;
  const Outcome a = twin_run(dir.path() / "a");
  const Outcome b = twin_run(dir.path() / "b");
  REQUIRE(a.rc == 0);
  REQUIRE(b.rc == 0);
  for (const char* file : {"decisions.jsonl", "evidence.jsonl", "predicted_track.json", "annotations.json"})
    CHECK(read(dir.path() / "a" / file) == read(dir.path() / "b" / file));
}

// Seeds 3 and 5 draw the operator's initiative of twin.json: they bring the hardener bottle
// along before the first step, so the expert has three interventions. Perception sees the
// bottle on the workplace and the hardener transfer's precondition fails; without
// perception the world model still believes the initial scene and the robot fetches a
// bottle that is gone.
TEST_CASE("switching perception off lowers the A-Score (Table 5's ablation, in kind)") {
  for (const char* seed : {"3", "5"}) {
    INFO("seed " << seed);
    const std::string spec = std::string("twin:fps=2,seed=") + seed;
    aura::test::TempDir dir;
    const Outcome full = twin_run(dir.path() / "full", {}, spec);
    INFO(full.out << full.err);
    REQUIRE(full.rc == 0);
    const auto gt = nlohmann::json::parse(read(dir.path() / "full" / "annotations.json"));
    REQUIRE(gt["interventions"].size() == 3);
    CHECK(succeeded_skills(full.summary).size() == 3);

    const Outcome blind = twin_run(dir.path() / "blind", {"workflow_config.monitors.perception.enabled=false"}, spec);
    INFO(blind.out << blind.err);
    REQUIRE(blind.rc == 0);
    CHECK(succeeded_skills(blind.summary).size() == 4);
    REQUIRE(blind.a_score >= 0.0);
    CHECK(blind.a_score < full.a_score);
  }
}

TEST_CASE("an offline run of the shipped hand-layup episode writes the same decisions.jsonl twice") {
  fs::path episode;
  for (const auto& e : fs::directory_iterator(kTask / "episodes"))
    if (fs::exists(e.path() / "workspace.mp4")) episode = e.path();
  REQUIRE(!episode.empty());
  aura::test::TempDir dir;
  const std::vector<std::string> replay{"workflow_config.monitors.replay.enabled=true",
                                        "workflow_config.monitors.replay.config.from=events"};
  std::string first;
  for (const char* name : {"a", "b"}) {
    auto o = base(dir.path() / name, replay);
    o.run.source = episode.string();
    const Outcome r = run(o);
    INFO(r.out << r.err);
    REQUIRE(r.rc == 0);
    CHECK(succeeded_skills(r.summary).size() >= 4);
    const std::string decisions = read(dir.path() / name / "decisions.jsonl");
    REQUIRE(!decisions.empty());
    if (first.empty()) first = decisions;
    else CHECK(decisions == first);
  }
}

// tea_preparation's default run with no model answering (the README's command): intent from
// the frames stands in for the model, and under --intent oracle the replay does; both
// figures pinned (10 fps, unpaced, deterministic). The robot's steps complete through its
// skills' effects, which observed_progress adopts from the world model.
TEST_CASE("tea preparation's default run without a model: intent from the frames, A-Score pinned beside the oracle's") {
  aura::test::TempDir dir;
  struct Case {
    std::string intent, stand_in, score;
  };
  for (const Case& c : {Case{"", "the observed_progress monitor (intent from the frames, no model) stands in", "0.949"},
                        Case{"oracle", "the replay monitor stands in", "0.950"}}) {
    INFO("--intent " << (c.intent.empty() ? "(default)" : c.intent));
    const fs::path out = dir.path() / (c.intent.empty() ? "perception" : c.intent);
    auto o = base(out, {"model_endpoints.default.base_url=http://127.0.0.1:9/v1"});
    o.task_dir = fs::path(AURA_SOURCE_DIR) / "tasks/tea_preparation";
    o.intent = c.intent;
    std::ostringstream said;
    aura::host::use_default_run(o, 0.0, said);
    CHECK(said.str().find(c.stand_in) != std::string::npos);
    const Outcome r = run(o);
    INFO(r.out << r.err);
    REQUIRE(r.rc == 0);
    CHECK(r.summary["stopped_by"] == "terminal");
    CHECK(r.summary["intent_source"] == (c.intent.empty() ? "perception" : "oracle"));
    CHECK(succeeded_skills(r.summary).size() == 6);
    CHECK(r.out.find("A-Score vs the twin's expert track: " + c.score) != std::string::npos);
  }
}

// Tea preparation through its twin. Its profile's perception entry is written for a
// segmentation service and its intent monitor needs a model, so both are off here; the
// replay monitor reads the twin's step states, and sim_poses takes the kettle's attributes
// (lid opened, filled) from the twin's object_attributes events, so the kettle transfer's
// precondition holds when fill_kettle ends: all six interventions fire.
TEST_CASE("tea preparation runs through its twin and the robot makes all six interventions") {
  aura::test::TempDir dir;
  auto o = base(dir.path() / "tea", {"workflow_config.monitors.perception.enabled=false",
                                     "workflow_config.monitors.intent.enabled=false"});
  o.task_dir = fs::path(AURA_SOURCE_DIR) / "tasks/tea_preparation";
  o.intent = "oracle";  // the case is about the robot's six interventions under perfect intent
  std::ostringstream said;
  aura::host::use_default_run(o, 0.0, said);
  o.run.source = "twin:fps=2";
  const Outcome r = run(o);
  INFO(r.out << r.err);
  REQUIRE(r.rc == 0);
  CHECK(r.summary["stopped_by"] == "terminal");
  CHECK(succeeded_skills(r.summary) ==
        std::vector<std::string>{"bring_water_bottle", "close_lid_and_switch_on_kettle", "return_water_bottle",
                                 "stage_cup", "stage_tea_bag", "return_tea_bag"});
  CHECK(r.a_score > 0.5);
  // The attributes reached the world model as sim_poses evidence, never as events.
  bool opened = false, filled = false;
  std::istringstream evidence(read(dir.path() / "tea" / "evidence.jsonl"));
  for (std::string line; std::getline(evidence, line);) {
    const auto row = nlohmann::json::parse(line);
    if (row["source"] != "sim_poses") continue;
    const auto kettle = row["patch"]["objects"].value("kettle", nlohmann::json::object());
    opened = opened || kettle.value("lid", "") == "open";
    filled = filled || kettle.value("filled", false);
  }
  CHECK(opened);
  CHECK(filled);
  CHECK(read(dir.path() / "tea" / "evidence.jsonl").find("object_attributes") == std::string::npos);
}

namespace {

const char* const kCuboids[] = {"red_cuboid_1", "red_cuboid_2", "blue_cuboid_1", "blue_cuboid_2", "green_cuboid_1"};

// A scripted model behind the local OpenAI-compatible server: it reads the world the engine
// put into its prompt and answers the engine's decision schema with the template
// pick_and_place_item and its arguments: the first cuboid (in scene order) still on the
// table, into the zone of its colour -- when the template is a candidate and the zone is
// among the region values the prompt offers. Every answer is kept in `answers`.
struct SortingModel {
  std::vector<nlohmann::json> answers;
  std::mutex mutex;

  std::string operator()(const nlohmann::json& request) {
    const auto prompt = nlohmann::json::parse(request.at("messages").at(1).at("content").get<std::string>());
    bool candidate = false;
    for (const auto& c : prompt.at("candidates"))
      candidate = candidate || (c.at("id") == "pick_and_place_item" && c.at("parameter_kinds").at("item") == "object");
    nlohmann::json answer = {{"decision", "WAIT"}, {"action", nullptr}, {"message", ""}, {"confidence", 0.9}, {"reason", "nothing left to sort"}};
    const auto& objects = prompt.at("world").at("objects");
    const auto& regions = prompt.value("values", nlohmann::json::object()).value("region", nlohmann::json::array());
    for (const char* id : kCuboids) {
      const auto& o = objects.at(id);
      const std::string zone = o.at("colour").get<std::string>() + "_zone";
      if (!candidate || o.at("location") != "table" || std::find(regions.begin(), regions.end(), zone) == regions.end()) continue;
      answer = {{"decision", "EXECUTE_ACTION"}, {"action", "pick_and_place_item"}, {"message", ""}, {"confidence", 0.9},
                {"reason", std::string(id) + " is the first cuboid on the table"},
                {"parameters", {{"item", id}, {"destination", zone}}}};
      break;
    }
    std::lock_guard<std::mutex> lock(mutex);
    answers.push_back(answer);
    return answer.dump();
  }
};

aura::host::HostRunOptions cuboid_run(const fs::path& out, const std::string& base_url, const fs::path& cache,
                                         const std::string& cache_mode) {
  auto o = base(out, {"model_endpoints.default.base_url=" + base_url, "model_endpoints.default.max_retries=0",
                      "model_endpoints.default.timeout_s=5"});
  o.task_dir = fs::path(AURA_SOURCE_DIR) / "tasks/cuboid_sorting";
  o.intent = "oracle";  // these cases are about the model and the planner, on the twin's step states
  std::ostringstream said;
  aura::host::use_default_run(o, 0.0, said);
  CHECK(said.str().find("replay monitor") != std::string::npos);
  o.run.source = "twin:fps=2";
  o.model_cache = cache;
  o.model_cache_mode = cache_mode;
  return o;
}

std::vector<nlohmann::json> jsonl(const fs::path& file) {
  std::vector<nlohmann::json> rows;
  std::istringstream in(read(file));
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) rows.push_back(nlohmann::json::parse(line));
  return rows;
}

}  // namespace

// Cuboid sorting through its twin: the person sorts red_cuboid_2 as the robot starts. The
// task has only its template skills; the hybrid engine's goal-driven fallback asks the
// model (real HTTP client, local server) whenever the robot is idle and the profile's goal
// does not hold, and runs pick_and_place_item with the arguments the model gave. The world
// the model reads comes from sim_poses on the twin's object poses, so it never sends the
// robot for the person's cuboid.
TEST_CASE("cuboid sorting runs through its twin with the hybrid engine's model over HTTP, and replays") {
  auto model = std::make_shared<SortingModel>();
  aura::test::FakeOpenAIServer::Options options;
  options.responder = [model](const nlohmann::json& request) { return (*model)(request); };
  aura::test::FakeOpenAIServer server(options);
  aura::test::TempDir dir;
  const fs::path cache = dir.path() / "model_cache";
  const Outcome r = run(cuboid_run(dir.path() / "live", server.base_url(), cache, "record"));
  INFO(r.out << r.err);
  REQUIRE(r.rc == 0);
  CHECK(r.summary["stopped_by"] == "terminal");
  CHECK(succeeded_skills(r.summary) ==
        std::vector<std::string>{"pick_and_place_item", "pick_and_place_item", "pick_and_place_item", "pick_and_place_item"});
  // The profile's goal holds in the last snapshot: every cuboid in the zone of its colour.
  const auto snapshots = jsonl(dir.path() / "live" / "snapshots.jsonl");
  REQUIRE(!snapshots.empty());
  for (const char* id : kCuboids) {
    const auto& o = snapshots.back()["objects"][id];
    CHECK(o["location"] == o["colour"].get<std::string>() + "_zone");
  }
  // Who decided: the model, every move, with the arguments it answered (in order); the
  // decision carries them to the executor as "parameters". The person's cuboid is never one.
  std::vector<nlohmann::json> given;
  for (const auto& a : model->answers)
    if (a["decision"] == "EXECUTE_ACTION") given.push_back(a["parameters"]);
  std::vector<nlohmann::json> moved;
  std::size_t asked = 0;
  for (const auto& d : jsonl(dir.path() / "live" / "decisions.jsonl")) {
    if (d.value("source", "") == "fallback:llm") ++asked;
    if (d["decision"] != "EXECUTE_ACTION") continue;
    CHECK(d["source"] == "fallback:llm");
    CHECK(d["action"] == "pick_and_place_item");
    CHECK(d["parameters"] == d["target"]);
    moved.push_back(d["parameters"]);
  }
  CHECK(moved == given);
  CHECK(moved == std::vector<nlohmann::json>{{{"item", "red_cuboid_1"}, {"destination", "red_zone"}},
                                             {{"item", "blue_cuboid_1"}, {"destination", "blue_zone"}},
                                             {{"item", "blue_cuboid_2"}, {"destination", "blue_zone"}},
                                             {{"item", "green_cuboid_1"}, {"destination", "green_zone"}}});
  // The predicted track carries each run's arguments, which the A-Score matches on
  // together with the skill id (docs/evaluation.md).
  const auto predicted = nlohmann::json::parse(read(dir.path() / "live" / "predicted_track.json"));
  std::vector<nlohmann::json> tracked;
  for (const auto& e : predicted["events"]) tracked.push_back(e.value("parameters", nlohmann::json()));
  CHECK(tracked == moved);
  CHECK(asked == server.request_count());
  CHECK(model->answers.size() == server.request_count());
  // Once the goal holds the engine stops asking: the last request comes before the last move ends.
  const auto last = jsonl(dir.path() / "live" / "decisions.jsonl").back();
  INFO(last.dump());
  CHECK(last["trace"].dump().find("goal holds") != std::string::npos);
  REQUIRE(r.a_score >= 0.0);
  CHECK(r.a_score > 0.5);
  std::printf("cuboid sorting: A-Score %.3f, %zu model calls\n", r.a_score, server.request_count());

  // Replayed from the record/replay cache with the server gone: the same decisions.
  server.stop();
  const Outcome replayed = run(cuboid_run(dir.path() / "replayed", server.base_url(), cache, "replay"));
  INFO(replayed.out << replayed.err);
  REQUIRE(replayed.rc == 0);
  CHECK(read(dir.path() / "replayed" / "decisions.jsonl") == read(dir.path() / "live" / "decisions.jsonl"));
}

// No model reachable (the port is closed): every model call fails fast, and the engine's
// planner (docs/decision-engine.md, "The planner") makes the goal's moves from the skills'
// preconditions and effects, with the model's failure in the trace. The person sorts
// red_cuboid_2 as the robot starts, so the robot sorts the other four, in catalog order.
// Offline runs are deterministic: the A-Score is pinned (the README quotes it).
TEST_CASE("cuboid sorting without a reachable model: the planner sorts every cuboid, A-Score pinned") {
  std::string closed_url;
  {
    aura::test::FakeOpenAIServer gone;
    closed_url = gone.base_url();
  }
  aura::test::TempDir dir;
  const Outcome r = run(cuboid_run(dir.path() / "nomodel", closed_url, dir.path() / "cache", "off"));
  INFO(r.out << r.err);
  REQUIRE(r.rc == 0);
  CHECK(r.summary["stopped_by"] == "terminal");
  CHECK(succeeded_skills(r.summary) ==
        std::vector<std::string>{"pick_and_place_item", "pick_and_place_item", "pick_and_place_item", "pick_and_place_item"});
  const auto snapshots = jsonl(dir.path() / "nomodel" / "snapshots.jsonl");
  REQUIRE(!snapshots.empty());
  for (const char* id : kCuboids) {
    const auto& o = snapshots.back()["objects"][id];
    CHECK(o["location"] == o["colour"].get<std::string>() + "_zone");
  }
  std::vector<nlohmann::json> moved;
  bool model_failed = false, plan_shown = false;
  for (const auto& d : jsonl(dir.path() / "nomodel" / "decisions.jsonl")) {
    const std::string trace = d["trace"].dump();
    model_failed = model_failed || trace.find("(model: model call failed") != std::string::npos;
    if (d["decision"] != "EXECUTE_ACTION") continue;
    CHECK(d["source"] == "fallback:planner");
    plan_shown = plan_shown || trace.find("plan: pick_and_place_item(") != std::string::npos;
    moved.push_back(d["parameters"]);
  }
  CHECK(model_failed);
  CHECK(plan_shown);
  CHECK(moved == std::vector<nlohmann::json>{{{"destination", "red_zone"}, {"item", "red_cuboid_1"}},
                                             {{"destination", "blue_zone"}, {"item", "blue_cuboid_1"}},
                                             {{"destination", "blue_zone"}, {"item", "blue_cuboid_2"}},
                                             {{"destination", "green_zone"}, {"item", "green_cuboid_1"}}});
  CHECK(r.out.find("A-Score vs the twin's expert track: 0.938 ") != std::string::npos);
  std::printf("cuboid sorting without a model (the planner): A-Score %.3f\n", r.a_score);
}
