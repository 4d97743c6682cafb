// aura-eval end to end: real process, real files, real exit codes.
#include <catch2/catch.hpp>

#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct Run {
  int status = -1;
  std::string out;
  std::string err;
};

const fs::path& work_dir() {
  static const fs::path dir = [] {
    const fs::path d = fs::path(AURA_BINARY_DIR) / "test_eval_cli_tmp";
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
  }();
  return dir;
}

std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

fs::path write(const std::string& name, const std::string& text) {
  const fs::path path = work_dir() / name;
  fs::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

Run aura_eval(const std::string& arguments) {
  const fs::path out = work_dir() / "stdout.txt";
  const fs::path err = work_dir() / "stderr.txt";
  const std::string command = "cd '" + work_dir().string() + "' && '" + AURA_EVAL_EXE + "' " + arguments + " >'" +
                              out.string() + "' 2>'" + err.string() + "'";
  const int raw = std::system(command.c_str());
  Run run;
  run.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  run.out = slurp(out);
  run.err = slurp(err);
  return run;
}

const char* kGt = R"({"duration": 10.0, "events": [{"skill": "a", "start": 2.0, "end": 6.0}]})";

}  // namespace

TEST_CASE("aura-eval score: table and JSON agree with the hand-derived value") {
  write("gt.json", kGt);
  write("pred.json", R"({"duration": 10.0, "events": [{"skill": "a", "start": 3.0, "end": 8.0}]})");
  const Run table = aura_eval("score --gt gt.json --pred pred.json");
  INFO(table.err);
  REQUIRE(table.status == 0);
  // A = 4/7.6 exp(-5/16) + 3.6/7.6 exp(-1/3) = 0.724...
  const double expected = 4.0 / 7.6 * std::exp(-5.0 / 16.0) + 3.6 / 7.6 * std::exp(-1.0 / 3.0);
  char expected_text[32];
  std::snprintf(expected_text, sizeof expected_text, "A-Score %.4f", expected);
  CHECK(table.out.rfind(expected_text, 0) == 0);
  const Run machine = aura_eval("score --gt gt.json --pred pred.json --json");
  REQUIRE(machine.status == 0);
  const json result = json::parse(machine.out);
  CHECK(result["a_score"].get<double>() == Approx(expected));
  CHECK(result["t_fp"].get<double>() == Approx(2.0));
  CHECK(result["z"].get<double>() == Approx(7.6));
  CHECK(result["events"][0]["matched"]["end"] == 8.0);
  CHECK(result["baselines"]["event_f1"] == 1.0);
  CHECK(aura_eval("score --gt gt.json --pred pred.json --json").out == machine.out);  // deterministic

  const Run params = aura_eval("score --gt gt.json --pred pred.json --json --alpha 2 --beta 2 --wait-weight 0");
  REQUIRE(params.status == 0);
  CHECK(json::parse(params.out)["a_score"].get<double>() == Approx(std::exp(-5.0 / 64.0)));
}

TEST_CASE("aura-eval score: annotations.json is accepted as ground truth") {
  write("episode/annotations.json", R"({"duration": 10.0, "interventions": [{"skill": "a", "start": 2.0, "end": 6.0}],
      "steps": [], "state_keyframes": []})");
  write("oracle.json", kGt);
  const Run run = aura_eval("score --gt episode/annotations.json --pred oracle.json --json");
  REQUIRE(run.status == 0);
  CHECK(json::parse(run.out)["a_score"].get<double>() == Approx(1.0));
}

TEST_CASE("aura-eval score: bad input names the file, the event and the field") {
  write("gt.json", kGt);
  const auto rejects = [](const std::string& pred, const std::string& message) {
    write("bad.json", pred);
    const Run run = aura_eval("score --gt gt.json --pred bad.json");
    INFO(run.err);
    CHECK(run.status == 2);
    CHECK(run.out.empty());
    CHECK(run.err.find(message) != std::string::npos);
  };
  rejects(R"({"duration": 10, "events": [{"skill": "a", "start": 1, "end": 2}, {"skill": "b", "start": 5, "end": 4}]})",
          "aura-eval: error: bad.json: /events/1/end: end 4.0 <= start 5.0");
  rejects(R"({"duration": 10, "events": [{"skill": "a", "start": -2, "end": 2}]})",
          "bad.json: /events/0/start: found -2.0, expected a time >= 0");
  rejects(R"({"duration": 10, "events": [{"skill": "a", "start": 2, "end": 12}]})",
          "bad.json: /events/0/end: end 12.0 is past the duration 10.0");
  rejects(R"({"duration": 0, "events": []})", "bad.json: /duration: found 0.0, expected a duration > 0 seconds");
  rejects(R"({"duration": 10, "events": [{"skill": "a", "start": 1e999, "end": 2}]})",
          "bad.json:1:53: invalid JSON: number overflow parsing '1e999', expected a finite number");
  rejects(R"({"duration": 10, "events": [{"skill": "a", "start": NaN, "end": 2}]})", "bad.json:1:");
  rejects("{\"duration\": 10,\n \"events\": [}", "bad.json:2:");
  rejects(R"({"duration": 10, "events": [{"start": 1, "end": 2}]})", "bad.json: /events/0/skill: missing, expected a string");

  const Run missing = aura_eval("score --gt gt.json --pred nowhere.json");
  CHECK(missing.status == 2);
  CHECK(missing.err.find("nowhere.json: no such file, expected a regular file") != std::string::npos);
  write("pred.json", kGt);
  const Run alpha = aura_eval("score --gt gt.json --pred pred.json --alpha 0");
  CHECK(alpha.status == 1);
  CHECK(alpha.err.find("alpha must be a finite number > 0, got 0.0") != std::string::npos);
  write("overfull.json", R"({"duration": 10, "events": [{"skill": "a", "start": 0, "end": 8}, {"skill": "a", "start": 1, "end": 9}]})");
  const Run overfull = aura_eval("score --gt overfull.json --pred pred.json");
  CHECK(overfull.status == 2);
  CHECK(overfull.err.find("overfull.json: /events: event lengths sum to 16.0 s") != std::string::npos);
}

TEST_CASE("aura-eval merge: decision ticks become a track") {
  write("decisions.jsonl",
        "{\"t\": 0, \"decision\": \"WAIT\", \"action\": null}\n"
        "{\"t\": 2, \"decision\": \"EXECUTE_ACTION\", \"action\": \"fetch\", \"target\": \"bottle\"}\n"
        "{\"t\": 3, \"decision\": \"EXECUTE_ACTION\", \"action\": \"fetch\"}\n"
        "{\"t\": 4, \"decision\": \"ASK_HUMAN\", \"action\": null}\n"
        "{\"t\": 8, \"decision\": \"EXECUTE_ACTION\", \"action\": \"hold\"}\n");
  const Run run = aura_eval("merge --decisions decisions.jsonl --duration 10 -o merged.json");
  INFO(run.err);
  REQUIRE(run.status == 0);
  const json track = json::parse(slurp(work_dir() / "merged.json"));
  CHECK(track == json::parse(R"({"duration": 10.0, "events": [{"skill": "fetch", "start": 2.0, "end": 4.0},
                                                               {"skill": "hold", "start": 8.0, "end": 10.0}]})"));
  const Run asked = aura_eval("merge --decisions decisions.jsonl --duration 10 -o merged2.json --decision-types EXECUTE");
  CHECK(asked.status == 1);
  CHECK(asked.err.find("unknown decision type \"EXECUTE\"") != std::string::npos);

  write("bad.jsonl", "{\"t\": 0, \"decision\": \"WAIT\"}\n{\"t\": 1, \"decision\": 5}\n");
  const Run bad = aura_eval("merge --decisions bad.jsonl --duration 10 -o merged3.json");
  CHECK(bad.status == 2);
  CHECK(bad.err.find("bad.jsonl:2: /decision: found number 5, expected a string") != std::string::npos);
  CHECK_FALSE(fs::exists(work_dir() / "merged3.json"));
  const Run no_duration = aura_eval("merge --decisions decisions.jsonl --duration -1 -o m.json");
  CHECK(no_duration.status == 1);
  CHECK(no_duration.err.find("--duration") != std::string::npos);
}

TEST_CASE("aura-eval adversaries: ten rows in JSON and a Figure 15 SVG") {
  const Run run = aura_eval("adversaries --json --svg adversaries.svg");
  INFO(run.err);
  REQUIRE(run.status == 0);
  const json rows = json::parse(run.out);
  REQUIRE(rows.size() == 10);
  CHECK(rows[0]["name"] == "oracle");
  CHECK(rows[0]["a_score"].get<double>() == Approx(1.0));
  for (const auto& row : rows) {
    for (const char* key : {"name", "a_score", "task_term", "wait_term", "q_wait", "baselines"}) CHECK(row.contains(key));
    CHECK(std::abs(row["a_score"].get<double>() - row["paper_a_score"].get<double>()) <= 0.05);
  }
  const std::string svg = slurp(work_dir() / "adversaries.svg");
  CHECK(svg.find("half_coverage") != std::string::npos);
  const Run table = aura_eval("adversaries");
  CHECK(table.out.find("| oracle | 1.00 |") != std::string::npos);
}

TEST_CASE("aura-eval intent: metrics and errors") {
  write("ann.json", R"({"duration": 20, "interventions": [],
      "steps": [{"step": "boil", "start": 0, "end": 10}, {"step": "pour", "start": 10, "end": 20}],
      "state_keyframes": [{"t": 0, "state": {"water_hot": false}}, {"t": 10, "state": {"water_hot": true}}]})");
  write("intent.jsonl",
        R"({"t": 5, "steps": {"boil": "in_progress", "pour": "pending"}, "current_action": "boil", "next_action": "pour", "state": {"water_hot": false}})"
        "\n"
        R"({"t": 15, "steps": {"boil": "completed", "pour": "in_progress"}, "current_action": "pour", "next_action": "none", "state": {"water_hot": false}})"
        "\n");
  const Run run = aura_eval("intent --gt ann.json --pred intent.jsonl --json");
  INFO(run.err);
  REQUIRE(run.status == 0);
  const json metrics = json::parse(run.out);
  CHECK(metrics["records"] == 2);
  CHECK(metrics["combined_f1"].get<double>() == Approx(1.0));
  CHECK(metrics["state_accuracy"].get<double>() == Approx(0.5));
  CHECK(aura_eval("intent --gt ann.json --pred intent.jsonl").out.find("Combined F1        1.0000") != std::string::npos);
  write("bad_intent.jsonl", R"({"t": 5, "steps": [], "current_action": "boil", "next_action": "pour", "state": {}})");
  const Run bad = aura_eval("intent --gt ann.json --pred bad_intent.jsonl");
  CHECK(bad.status == 2);
  CHECK(bad.err.find("bad_intent.jsonl:1: /steps: found array, expected an object step -> status") != std::string::npos);
}

TEST_CASE("aura-eval plot and batch write their files") {
  write("gt.json", kGt);
  write("p1.json", R"({"duration": 10.0, "events": [{"skill": "a", "start": 3.0, "end": 8.0}]})");
  write("p2.json", R"({"duration": 10.0, "events": [{"skill": "b", "start": 1.0, "end": 2.0}]})");
  REQUIRE(aura_eval("plot --gt gt.json --pred p1.json --pred p2.json -o timeline.svg").status == 0);
  const std::string svg = slurp(work_dir() / "timeline.svg");
  CHECK(svg.find(">p1.json<") != std::string::npos);
  CHECK(svg.find(">p2.json<") != std::string::npos);
  REQUIRE(aura_eval("plot --gt gt.json --pred p1.json -o timeline.png").status == 0);
  CHECK(slurp(work_dir() / "timeline.png").substr(1, 3) == "PNG");
  const Run pdf = aura_eval("plot --gt gt.json --pred p1.json -o timeline.pdf");
  CHECK(pdf.status == 1);
  CHECK(pdf.err.find("expected a .svg or .png") != std::string::npos);

  write("runs/hybrid/ep1/gt.json", kGt);
  write("runs/hybrid/ep1/track.json", kGt);
  REQUIRE(aura_eval("batch runs -o report.md").status == 0);
  const std::string report = slurp(work_dir() / "report.md");
  CHECK(report.find("| hybrid | ep1 | 1.0000 |") != std::string::npos);
  CHECK(report.find("**mean of 1**") != std::string::npos);
  const Run empty = aura_eval("batch nowhere -o r.md");
  CHECK(empty.status == 1);
  CHECK(empty.err.find("nowhere: not a directory") != std::string::npos);
}

TEST_CASE("aura-eval score: ground truth with alternative schedules, and its errors") {
  write("dtn/gt.json", R"({"duration": 10.0, "events": [{"alternatives": [
      {"skill": "a", "start": 2.0, "end": 6.0},
      {"phases": [{"skill": "b", "start": 1.0, "end": 3.0}, {"skill": "c", "start": 4.0, "end": 6.0}]}]}]})");
  write("dtn/second.json", R"({"duration": 10.0, "events": [{"skill": "b", "start": 1.0, "end": 3.0},
      {"skill": "c", "start": 4.0, "end": 6.0}]})");
  const Run second = aura_eval("score --gt dtn/gt.json --pred dtn/second.json --json");
  INFO(second.err);
  REQUIRE(second.status == 0);
  const json result = json::parse(second.out);
  CHECK(result["a_score"].get<double>() == Approx(1.0));
  CHECK(result["alternatives"] == json{1});
  CHECK(result["t_wait"].get<double>() == Approx(6.0));  // the second schedule's
  CHECK(result["events"].size() == 2);
  CHECK(aura_eval("score --gt dtn/gt.json --pred dtn/second.json").out.find(
            "alternatives chosen (per disjunction, from 0): 1") != std::string::npos);
  write("dtn/bad.json", R"({"duration": 10.0, "events": [{"skill": "a", "alternatives": [{"phases": []}]}]})");
  const Run bad = aura_eval("score --gt dtn/bad.json --pred dtn/second.json");
  CHECK(bad.status == 2);
  CHECK(bad.err.find("dtn/bad.json: /events/0/skill: found beside \"alternatives\"") != std::string::npos);
  CHECK(bad.err.find("dtn/bad.json: /events/0/alternatives/0/phases: found an empty array, expected a non-empty array "
                     "of events (the alternative's phases)") != std::string::npos);
  const Run suite = aura_eval("adversaries --alternatives --json");
  REQUIRE(suite.status == 0);
  CHECK(json::parse(suite.out).size() == 6);
}
