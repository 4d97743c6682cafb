// Figures and reports: SVG/PNG timelines, JSON shapes, tables and batch reports.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <regex>

#include <cmath>

#include <cmath>

#include <opencv2/imgcodecs.hpp>
#include <spdlog/fmt/fmt.h>
#include <spdlog/fmt/fmt.h>

#include "aura/eval/plot.hpp"
#include "aura/eval/report.hpp"

using namespace aura::eval;
namespace fs = std::filesystem;

namespace {
std::size_t count(const std::string& text, const std::string& needle) {
  std::size_t n = 0;
  for (auto at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1)) ++n;
  return n;
}
fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::path(AURA_BINARY_DIR) / "test_eval_tmp" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}
void write(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream(path) << text;
}
}  // namespace

TEST_CASE("Plot: one bar per interval, coloured by skill, deterministic") {
  const std::vector<TimelineRow> rows = {
      {"GT", Track{100.0, {{"b", 10.0, 20.0}, {"a", 30.0, 50.0}}}},
      {"pred <1>", Track{100.0, {{"a", 32.0, 48.0}, {"c", 60.0, 70.0}, {"a", 80.0, 90.0}}}}};
  const std::string svg = render_timeline_svg(rows, "Demo & test");
  CHECK(svg.rfind("<svg", 0) == 0);
  CHECK(svg == render_timeline_svg(rows, "Demo & test"));
  CHECK(svg.find("Demo &amp; test") != std::string::npos);
  CHECK(svg.find("pred &lt;1&gt;") != std::string::npos);
  // Skills sorted a, b, c take the first three palette colours; each appears once in the
  // legend plus once per bar.
  CHECK(count(svg, "fill=\"#1f77b4\"") == 1 + 3);  // a
  CHECK(count(svg, "fill=\"#ff7f0e\"") == 1 + 1);  // b
  CHECK(count(svg, "fill=\"#2ca02c\"") == 1 + 1);  // c
  // Bars sit at x = left + width * t / T: a [30, 50] -> 190 + 790 * 0.3 = 427.
  CHECK(svg.find("<rect x=\"427.00\"") != std::string::npos);
  for (const char* tick : {">0<", ">50<", ">100<"}) CHECK(svg.find(tick) != std::string::npos);
}

TEST_CASE("Plot: moves of one template are told apart by their arguments where the bar is wide enough") {
  Event wide{"pick_and_place_item", 10.0, 40.0};
  wide.parameters = {{"item", "red_cuboid_1"}, {"destination", "red_zone"}};
  Event narrow{"pick_and_place_item", 50.0, 51.0};
  narrow.parameters = {{"item", "blue_cuboid_1"}, {"destination", "blue_zone"}};
  const std::string svg = render_timeline_svg({{"run", Track{100.0, {wide, narrow}}}}, "moves");
  // Values in key order, white on the bar, starting 3 px into it (190 + 790 * 0.1 + 3).
  CHECK(svg.find("<text x=\"272.00\" y=\"60.32\" font-size=\"10\" text-anchor=\"start\" fill=\"#ffffff\">"
                 "red_zone red_cuboid_1</text>") != std::string::npos);
  CHECK(svg.find("blue_cuboid_1") == std::string::npos);  // 7.9 px wide: no room
  CHECK(count(svg, "pick_and_place_item") == 1);           // the legend names the skill once
}

TEST_CASE("Plot: PNG output is a decodable image; unknown extensions are refused") {
  const fs::path dir = fresh_dir("plot");
  const std::vector<TimelineRow> rows = {{"GT", Track{10.0, {{"a", 1.0, 4.0}}}}};
  write_timeline(rows, "t", (dir / "t.png").string());
  const cv::Mat image = cv::imread((dir / "t.png").string());
  REQUIRE_FALSE(image.empty());
  CHECK(image.cols == 1000);
  write_timeline(rows, "t", (dir / "t.svg").string());
  CHECK(fs::file_size(dir / "t.svg") > 100);
  CHECK_THROWS_WITH(write_timeline(rows, "t", (dir / "t.pdf").string()), Catch::Contains("expected a .svg or .png"));
}

TEST_CASE("Report: score JSON carries every term and one entry per GT event") {
  const Track gt{10.0, {{"a", 2.0, 6.0}, {"b", 7.0, 9.0}}};
  const Track pred{10.0, {{"a", 3.0, 6.0}}};
  const auto result = compute_ascore(gt, pred);
  const auto json = to_json(result, compute_baselines(gt, pred));
  for (const char* key : {"a_score", "task_term", "wait_term", "q_wait", "t_fp", "t_wait", "z", "events", "baselines"})
    CHECK(json.contains(key));
  REQUIRE(json["events"].size() == 2);
  CHECK(json["events"][0]["matched"] == nlohmann::json{{"start", 3.0}, {"end", 6.0}});
  CHECK(json["events"][1]["matched"].is_null());
  CHECK(json["events"][1]["q"] == 0.0);
  CHECK(json["a_score"].get<double>() == Approx(result.a_score));
  for (const char* key : {"event_f1", "miou", "macc", "p_agree", "f1_at_10", "f1_at_25", "f1_at_50", "edit"})
    CHECK(json["baselines"].contains(key));
  const std::string table = format_score_table(result, compute_baselines(gt, pred), {});
  CHECK(table.find("A-Score 0.") == 0);
  CHECK(table.find("    1  b") != std::string::npos);
}

TEST_CASE("Batch: one row per episode and configuration, with means") {
  const fs::path runs = fresh_dir("runs");
  const std::string gt = R"({"duration": 20, "interventions": [{"skill": "a", "start": 2, "end": 6}],
    "steps": [{"step": "s1", "start": 0, "end": 10}, {"step": "s2", "start": 10, "end": 20}], "state_keyframes": []})";
  write(runs / "hybrid" / "ep1" / "annotations.json", gt);
  write(runs / "hybrid" / "ep1" / "track.json", R"({"duration": 20, "events": [{"skill": "a", "start": 2, "end": 6}]})");
  write(runs / "hybrid" / "ep1" / "intent.jsonl",
        R"({"t": 5, "steps": {"s1": "in_progress", "s2": "pending"}, "current_action": "s1", "next_action": "s2", "state": {}})"
        "\n");
  write(runs / "hybrid" / "ep2" / "gt.json", R"({"duration": 20, "events": [{"skill": "a", "start": 2, "end": 6}]})");
  write(runs / "hybrid" / "ep2" / "decisions.jsonl",
        "{\"t\": 0, \"decision\": \"WAIT\"}\n{\"t\": 12, \"decision\": \"EXECUTE_ACTION\", \"action\": \"b\"}\n"
        "{\"t\": 14, \"decision\": \"WAIT\"}\n");
  write(runs / "bt-only" / "ep1" / "gt.json", R"({"duration": 20, "events": [{"skill": "a", "start": 2, "end": 6}]})");
  write(runs / "bt-only" / "ep1" / "track.json", R"({"duration": 20, "events": []})");

  const auto rows = evaluate_runs(runs.string(), {});
  REQUIRE(rows.size() == 3);
  CHECK(rows[0].configuration == "bt-only");
  CHECK(rows[1].episode == "ep1");
  CHECK(rows[1].ascore.a_score == Approx(1.0));
  CHECK(rows[1].has_intent);
  CHECK(rows[1].intent.combined_f1 == Approx(1.0));
  // ep2: b [12, 14] is pure pollution: T_fp = 2, T_wait = 16, Z = 4 + 9.6.
  CHECK(rows[2].ascore.t_fp == Approx(2.0));
  CHECK(rows[2].ascore.a_score == Approx(9.6 / 13.6 * std::exp(-2.0 / 16.0)));
  const std::string report = format_batch_report(rows, {});
  CHECK(report.find("| hybrid | ep1 | 1.0000 |") != std::string::npos);
  const double mean = (1.0 + 9.6 / 13.6 * std::exp(-2.0 / 16.0)) / 2.0;
  CHECK(report.find(fmt::format("| **hybrid** | **mean of 2** | {:.4f} |", mean)) != std::string::npos);
  CHECK(report.find("| **bt-only** | **mean of 1** | 0.7059 |") != std::string::npos);  // silent: 9.6 / 13.6

  write(runs / "broken" / "ep1" / "track.json", R"({"duration": 20, "events": []})");
  CHECK_THROWS_WITH(evaluate_runs(runs.string(), {}), Catch::Contains("no ground truth"));
}
