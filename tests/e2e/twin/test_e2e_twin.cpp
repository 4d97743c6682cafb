// The main job through the workspace twin, end to end (run_task, real plugins): the
// hand-layup run fires the four interventions of paper §5.4; switching perception off
// lowers the A-Score against the twin's expert track; an offline run of the shipped episode
// writes the same decisions.jsonl twice. Low frame rates keep it to seconds.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include <nlohmann/json.hpp>

#include "aura/runtime/host_run.hpp"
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

aura::runtime::HostRunOptions base(const fs::path& out, std::vector<std::string> overrides = {}) {
  aura::runtime::HostRunOptions o;
  o.task_dir = kTask;
  o.overrides = std::move(overrides);
  o.plugin_paths = {fs::path(AURA_BINARY_DIR) / "lib/aura/plugins"};
  o.run.out_dir = out;
  o.run.print_decisions = false;
  o.run.progress = false;
  return o;
}

Outcome run(const aura::runtime::HostRunOptions& o) {
  Outcome r;
  std::ostringstream out, err;
  r.rc = aura::runtime::run_task(o, out, err);
  r.out = out.str();
  r.err = err.str();
  std::ifstream summary(*o.run.out_dir / "summary.json");
  if (summary) r.summary = nlohmann::json::parse(summary);
  std::smatch m;
  if (std::regex_search(r.out, m, std::regex("A-Score vs [^:]*: ([0-9.]+)"))) r.a_score = std::stod(m[1]);
  return r;
}

// The default run's configuration on a 2 fps twin, not paced.
Outcome twin_run(const fs::path& out, std::vector<std::string> overrides = {}, const std::string& spec = "twin:fps=2") {
  auto o = base(out, std::move(overrides));
  std::ostringstream said;
  aura::runtime::use_default_run(o, 0.0, said);
  CHECK(said.str().find("replay monitor") != std::string::npos);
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

TEST_CASE("two runs on the twin write the same decisions, evidence and track") {
  aura::test::TempDir dir;
  const Outcome a = twin_run(dir.path() / "a");
  const Outcome b = twin_run(dir.path() / "b");
  REQUIRE(a.rc == 0);
  REQUIRE(b.rc == 0);
  for (const char* file : {"decisions.jsonl", "evidence.jsonl", "predicted_track.json", "annotations.json"})
    CHECK(read(dir.path() / "a" / file) == read(dir.path() / "b" / file));
}

// Seed 3 draws the operator's initiative of twin.json: they bring the hardener bottle along
// before the first step, so the expert has three interventions. Perception sees the bottle
// on the workplace and the hardener transfer's precondition fails; without perception the
// world model still believes the initial scene and the robot fetches a bottle that is gone.
TEST_CASE("switching perception off lowers the A-Score (Table 5's ablation, in kind)") {
  aura::test::TempDir dir;
  const Outcome full = twin_run(dir.path() / "full", {}, "twin:fps=2,seed=3");
  INFO(full.out << full.err);
  REQUIRE(full.rc == 0);
  const auto gt = nlohmann::json::parse(read(dir.path() / "full" / "annotations.json"));
  REQUIRE(gt["interventions"].size() == 3);
  CHECK(succeeded_skills(full.summary).size() == 3);

  const Outcome blind = twin_run(dir.path() / "blind", {"workflow_config.monitors.perception.enabled=false"},
                                 "twin:fps=2,seed=3");
  INFO(blind.out << blind.err);
  REQUIRE(blind.rc == 0);
  CHECK(succeeded_skills(blind.summary).size() == 4);
  REQUIRE(blind.a_score >= 0.0);
  CHECK(blind.a_score < full.a_score);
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

// Tea preparation through its twin. Its profile's perception entry is written for a
// segmentation service and its intent monitor needs a model, so both are off here; the
// replay monitor reads the twin's step states. The kettle transfer needs kettle.lid and
// kettle.filled, object attributes no shipped monitor reports yet, so it cannot fire: the
// other five interventions must.
TEST_CASE("tea preparation runs through its twin and the robot fetches and tidies") {
  aura::test::TempDir dir;
  auto o = base(dir.path() / "tea", {"workflow_config.monitors.perception.enabled=false",
                                     "workflow_config.monitors.intent.enabled=false"});
  o.task_dir = fs::path(AURA_SOURCE_DIR) / "tasks/tea_preparation";
  std::ostringstream said;
  aura::runtime::use_default_run(o, 0.0, said);
  o.run.source = "twin:fps=2";
  const Outcome r = run(o);
  INFO(r.out << r.err);
  REQUIRE(r.rc == 0);
  CHECK(r.summary["stopped_by"] == "terminal");
  CHECK(succeeded_skills(r.summary) == std::vector<std::string>{"bring_water_bottle", "return_water_bottle", "stage_cup",
                                                                "stage_tea_bag", "return_tea_bag"});
  CHECK(r.a_score > 0.5);
}
