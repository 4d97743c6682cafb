// Study files: the loader refuses what it cannot run with every problem named, and the
// shipped studies/paper.json, run by the real aura-eval on the shipped episodes, gives
// exactly the tables and the plot in docs/evaluation.md (offline runs are deterministic).
#include <catch2/catch.hpp>

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "aura/eval/study.hpp"
#include "aura/json/diagnostic.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Every diagnostic of parse_study on `document`, one a line; "" when it is accepted.
std::string problems(const json& document) {
  try {
    (void)aura::eval::parse_study(document, "study.json", "/base");
  } catch (const aura::DiagnosticError& e) {
    return e.what();
  }
  return "";
}

json minimal() {
  return json::parse(R"({"format": "aura-study/1",
    "episodes": [{"name": "a", "task": "tasks/x", "source": "tasks/x/episodes/e"}],
    "tables": [{"name": "t", "kind": "ablation", "intent": ["oracle"]}]})");
}

// The text between "<!-- begin -->" and "<!-- end -->" markers, without the markers' lines.
std::string between(const std::string& text, const std::string& begin, const std::string& end) {
  const auto b = text.find(begin);
  const auto e = text.find(end);
  REQUIRE(b != std::string::npos);
  REQUIRE(e != std::string::npos);
  const auto start = text.find('\n', b) + 1;
  return text.substr(start, e - start);
}

// The cells after a row's label: "| oracle | none | on |" -> "0.906 | 0.925 | ...".
std::string cells_after(const std::string& report, const std::string& label) {
  const auto at = report.find("\n" + label);
  REQUIRE(at != std::string::npos);
  const auto start = at + 1 + label.size();
  return report.substr(start, report.find('\n', start) - start);
}

}  // namespace

TEST_CASE("study files: accepted, with paths resolved against the study's folder") {
  const aura::eval::Study study = aura::eval::parse_study(minimal(), "study.json", "/base");
  REQUIRE(study.episodes.size() == 1);
  CHECK(study.episodes[0].task == "/base/tasks/x");
  CHECK(study.episodes[0].source == "/base/tasks/x/episodes/e");
  REQUIRE(study.tables.size() == 1);
  CHECK(study.tables[0].previous_state == std::vector<aura::eval::Memory>{aura::eval::Memory::none});
  CHECK(study.tables[0].perception == std::vector<bool>{true});
}

TEST_CASE("study files: every problem with the file, its pointer and what was expected") {
  json d = minimal();
  d["format"] = "aura-study/2";
  d["tables"][0]["intent"] = json::array({"oracle", "vlm"});
  const std::string text = problems(d);
  CHECK(text.find("study.json: /format:") != std::string::npos);
  CHECK(text.find("study.json: /tables/0/intent/1:") != std::string::npos);

  d = minimal();
  d["episodes"].push_back(d["episodes"][0]);
  d["tables"][0]["plot"] = "latency.png";
  d["tables"].push_back({{"name", "t"}, {"kind", "latency"}, {"intent", {"oracle"}}, {"perception", {true}}});
  const std::string rules = problems(d);
  CHECK(rules.find("study.json: /episodes/1/name: found \"a\" again, expected a unique name") != std::string::npos);
  CHECK(rules.find("study.json: /tables/0/plot: found on an ablation table, expected it only on a latency table") !=
        std::string::npos);
  CHECK(rules.find("study.json: /tables/1/name: found \"t\" again") != std::string::npos);
  CHECK(rules.find("study.json: /tables/1/latency_s: missing") != std::string::npos);
  CHECK(rules.find("study.json: /tables/1/perception: found on a latency table") != std::string::npos);

  d = minimal();
  d["tables"][0]["extra"] = 1;
  d["episodes"][0].erase("source");
  CHECK(problems(d).find("study.json: /tables/0") != std::string::npos);  // the unknown "extra"
  CHECK(problems(d).find("study.json: /episodes/0") != std::string::npos);  // no "source"

  d = minimal();
  d["tables"][0] = {{"name", "l"}, {"kind", "latency"}, {"intent", {"oracle"}}, {"latency_s", {-1}}};
  CHECK(problems(d).find("study.json: /tables/0/latency_s/0:") != std::string::npos);
  CHECK(problems(minimal()).empty());
}

TEST_CASE("study files: a file that is not JSON is refused with its line") {
  const fs::path file = fs::path(AURA_BINARY_DIR) / "test_study_bad.json";
  std::ofstream(file) << "{\"format\": \"aura-study/1\",\n  \"episodes\": [}\n";
  try {
    (void)aura::eval::load_study(file.string());
    FAIL("accepted");
  } catch (const aura::DiagnosticError& e) {
    CHECK(std::string(e.what()).find(file.string() + ":2:") != std::string::npos);
  }
}

TEST_CASE("the paper's study on the shipped episodes reproduces docs/evaluation.md") {
  const fs::path out = fs::path(AURA_BINARY_DIR) / "test_study_paper";
  fs::remove_all(out);
  const std::string command = std::string("cd '") + AURA_SOURCE_DIR + "' && '" + AURA_EVAL_EXE +
                              "' study studies/paper.json --out '" + out.string() + "' >'" + out.string() +
                              ".md' 2>'" + out.string() + ".err'";
  const int raw = std::system(command.c_str());
  const std::string report = slurp(out.string() + ".md");
  const std::string err = slurp(out.string() + ".err");
  INFO(err);
  REQUIRE(WIFEXITED(raw));
  REQUIRE(WEXITSTATUS(raw) == 0);

  // Every figure as the docs quote it.
  const std::string docs = slurp(fs::path(AURA_SOURCE_DIR) / "docs" / "evaluation.md");
  CHECK(report == between(docs, "<!-- study:paper:begin -->", "<!-- study:paper:end -->"));

  // No model cache: the model conditions are skipped, each table saying so in one line.
  CHECK(err.find("study: table5: skipped 12 model run(s): they need a model's recorded answers; pass --model-cache DIR") !=
        std::string::npos);
  CHECK(err.find("study: latency: skipped 12 model run(s)") != std::string::npos);
  CHECK(report.find("n/a: a model-free intent source keeps no previous state") != std::string::npos);
  CHECK(report.find("n/a: the task's profile has no intent monitor: model/none/on on cuboid_sorting") != std::string::npos);
  CHECK(report.find("failed") == std::string::npos);

  // Latency 0 in latency mode is the blocking run: the same figures as the ablation's rows.
  for (const char* source : {"perception", "noisy", "oracle"})
    CHECK(cells_after(report, std::string("| ") + source + " | 0 s |") ==
          cells_after(report, std::string("| ") + source + " | none | on |"));
  // The oracle loses A-Score as its answers come later.
  CHECK(cells_after(report, "| oracle | 0 s |") != cells_after(report, "| oracle | 16 s |"));

  // The plot: the docs' figure, pixel for pixel.
  const cv::Mat plot = cv::imread((out / "latency.png").string());
  const cv::Mat shipped = cv::imread((fs::path(AURA_SOURCE_DIR) / "docs" / "images" / "study_latency.png").string());
  REQUIRE(!plot.empty());
  REQUIRE(!shipped.empty());
  CHECK(plot.cols == 760);
  CHECK(plot.rows == 440);
  REQUIRE(plot.size() == shipped.size());
  CHECK(cv::countNonZero(cv::Mat(plot != shipped).reshape(1)) == 0);

  // Each run kept its outputs and its console output.
  const fs::path run = out / "table5" / "oracle-none-perception_on" / "hand_layup";
  CHECK(fs::exists(run / "predicted_track.json"));
  CHECK(slurp(run / "run.log").find("intent:    oracle") != std::string::npos);
  CHECK(json::parse(slurp(run / "summary.json"))["intent_source"] == "oracle");
}
