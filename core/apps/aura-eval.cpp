// aura-eval: offline evaluation of recorded runs (docs/evaluation.md). A thin main over
// aura_eval: parse the command line, load the inputs, print tables or JSON.
#include <csignal>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "aura/eval/adversaries.hpp"
#include "aura/eval/alternatives.hpp"
#include "aura/eval/ascore.hpp"
#include "aura/eval/baselines.hpp"
#include "aura/eval/decisions.hpp"
#include "aura/eval/intent.hpp"
#include "aura/eval/plot.hpp"
#include "aura/eval/report.hpp"
#include "aura/eval/study.hpp"
#include "aura/eval/track.hpp"
#include "aura/export/lerobot.hpp"
#include "aura/host/study_run.hpp"

namespace {

using namespace aura::eval;

void add_params(CLI::App& command, AScoreParams& params) {
  command.add_option("--alpha", params.alpha, "timing scale: sigma_i = alpha * L_i (default 1)");
  command.add_option("--beta", params.beta, "wait pollution scale (default 1)");
  command.add_option("--wait-weight", params.wait_weight, "weight w_w of the WAIT slice (default 0.6)");
}

void write_file(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out) throw std::runtime_error(path + ": cannot write file");
}

void warn_duration_mismatch(const Track& gt, const Track& predictions, const std::string& pred_path) {
  if (predictions.duration != gt.duration)
    spdlog::warn("{}: duration {} differs from the ground truth's {}; predictions are clipped to [0, {}]", pred_path,
                 format_seconds(predictions.duration), format_seconds(gt.duration), format_seconds(gt.duration));
}

std::set<std::string> split_types(const std::string& list) {
  std::set<std::string> types;
  std::stringstream stream(list);
  std::string item;
  while (std::getline(stream, item, ','))
    if (!item.empty()) types.insert(item);
  return types;
}

// Every subcommand's flags (CLI11 writes into these).
struct Args {
  AScoreParams params;
  bool json = false;
  std::string gt_path, pred_path;
  std::string decisions_path, merge_output, decision_types = "EXECUTE_ACTION";
  double duration = 0.0;
  std::string svg_path;
  bool alternatives = false;
  std::string annotations_path, intent_path;
  std::vector<std::string> plot_preds;
  std::string plot_output, plot_title = "Interventions";
  std::string runs_dir, report_path;
  std::string study_path, study_out, study_cache;
  std::vector<std::string> plugin_paths;
  std::vector<std::string> export_paths;  // EPISODE... OUT
  aura::exporter::LeRobotExportOptions lerobot;
};

void run_score(const Args& a) {
  const Track gt = load_ground_truth(a.gt_path);
  const Track predictions = load_track(a.pred_path);
  warn_duration_mismatch(gt, predictions, a.pred_path);
  const AScoreResult result = compute_ascore(gt, predictions, a.params);
  const Baselines baselines = compute_baselines(chosen_schedule(gt, result), predictions);
  std::cout << (a.json ? to_json(result, baselines).dump(2) + "\n" : format_score_table(result, baselines, a.params));
}

void run_merge(const Args& a) {
  if (!std::isfinite(a.duration) || a.duration <= 0.0)
    throw std::invalid_argument("--duration: found " + format_seconds(a.duration) + ", expected seconds > 0");
  const auto ticks = parse_decision_log(read_text_file(a.decisions_path), a.decisions_path);
  const Track track = merge_ticks(ticks, a.duration, split_types(a.decision_types));
  write_file(a.merge_output, to_json(track).dump(2) + "\n");
  spdlog::info("{}: {} ticks -> {} intervals in {}", a.decisions_path, ticks.size(), track.events.size(),
               a.merge_output);
}

// --alternatives: the alternative-schedule suite, its ground truth drawn once per plan.
void run_dtn_adversaries(const Args& a) {
  const auto scores = score_dtn_adversaries(a.params);
  std::cout << (a.json ? to_json(scores).dump(2) + "\n" : format_dtn_adversary_table(scores));
  if (a.svg_path.empty()) return;
  const Track gt = dtn_adversary_ground_truth();
  std::vector<TimelineRow> rows{{"ground truth, first plan", resolve_schedule(gt, {0})},
                                {"ground truth, second plan", resolve_schedule(gt, {1})}};
  for (const auto& s : scores) rows.push_back({s.adversary.name, s.adversary.predictions});
  write_timeline(rows, "Alternative schedules and adversary predictions", a.svg_path);
}

void run_adversaries(const Args& a) {
  if (a.alternatives) return run_dtn_adversaries(a);
  const auto scores = score_adversaries(a.params);
  std::cout << (a.json ? to_json(scores).dump(2) + "\n" : format_adversary_table(scores));
  if (a.svg_path.empty()) return;
  std::vector<TimelineRow> rows{{"ground truth", adversary_ground_truth()}};
  for (const auto& s : scores) rows.push_back({s.adversary.name, s.adversary.predictions});
  write_timeline(rows, "Synthetic ground truth and adversary predictions", a.svg_path);
}

void run_intent(const Args& a) {
  const Annotations annotations = load_annotations(a.annotations_path);
  const auto records = parse_intent_log(read_text_file(a.intent_path), a.intent_path);
  const IntentMetrics metrics = score_intent(annotations, records);
  std::cout << (a.json ? to_json(metrics).dump(2) + "\n" : format_intent_table(metrics));
}

void run_plot(const Args& a) {
  Track gt = load_ground_truth(a.gt_path);
  const bool alternatives = !gt.disjunctions.empty();  // drawn with every first alternative
  if (alternatives) gt = resolve_schedule(gt, std::vector<std::size_t>(gt.disjunctions.size(), 0));
  std::vector<TimelineRow> rows{{alternatives ? "ground truth (first alternatives)" : "ground truth", gt}};
  for (const auto& path : a.plot_preds) {
    Track predictions = load_track(path);
    warn_duration_mismatch(rows.front().track, predictions, path);
    rows.push_back({path.substr(path.find_last_of('/') + 1), normalize_predictions(predictions, rows.front().track.duration)});
  }
  write_timeline(rows, a.plot_title, a.plot_output);
}

void run_export_lerobot(const Args& a) {
  auto options = a.lerobot;
  options.episodes.assign(a.export_paths.begin(), a.export_paths.end() - 1);
  options.out = a.export_paths.back();
  const auto summary = aura::exporter::export_lerobot(options);
  std::cout << "exported " << summary.episodes << " episodes, " << summary.frames << " frames at " << summary.fps
            << " fps to " << options.out.string() << "\n";
}

void run_batch(const Args& a) { write_file(a.report_path, format_batch_report(evaluate_runs(a.runs_dir, a.params), a.params)); }

// study: every condition run through the host, then the tables on stdout (and -o).
void run_study(const Args& a) {
  const Study study = load_study(a.study_path);
  aura::host::StudyRunOptions options;
  options.out_dir = a.study_out;
  if (!a.study_cache.empty()) options.model_cache = a.study_cache;
  for (const auto& p : a.plugin_paths) options.plugin_paths.emplace_back(p);
  const auto level = spdlog::get_level();
  spdlog::set_level(spdlog::level::err);  // the runs' plugin logs; each run's console output is in its run.log
  const auto results = aura::host::run_study(study, options, std::cerr);
  spdlog::set_level(level);
  const std::string report = aura::host::study_report(study, results, options);
  if (!a.report_path.empty()) write_file(a.report_path, report);
  std::cout << report;
}

using Command = void (*)(const Args&);

// The subcommands with their flags, each paired with what runs it.
std::vector<std::pair<CLI::App*, Command>> add_commands(CLI::App& app, Args& a) {
  auto* score = app.add_subcommand("score", "A-Score and baselines of one prediction track");
  score->add_option("--gt", a.gt_path, "ground truth: a track or an episode's annotations.json")->required();
  score->add_option("--pred", a.pred_path, "prediction track")->required();
  add_params(*score, a.params);
  score->add_flag("--json", a.json, "machine-readable output");

  auto* merge = app.add_subcommand("merge", "merge a decision log's ticks into a prediction track");
  merge->add_option("--decisions", a.decisions_path, "decision log (JSON Lines)")->required();
  merge->add_option("--duration", a.duration, "episode duration T in seconds")->required();
  merge->add_option("-o,--output", a.merge_output, "track file to write")->required();
  merge->add_option("--decision-types", a.decision_types,
                    "comma-separated decision types whose ticks are interventions (default EXECUTE_ACTION)");

  auto* adversaries = app.add_subcommand("adversaries", "the synthetic adversary suite (paper Table 2)");
  adversaries->add_flag("--json", a.json, "machine-readable output");
  adversaries->add_option("--svg", a.svg_path, "also draw the prediction timelines (paper Figure 15)");
  adversaries->add_flag("--alternatives", a.alternatives, "the alternative-schedule suite (paper §6) instead");
  add_params(*adversaries, a.params);

  auto* intent = app.add_subcommand("intent", "score the intent monitor's per-call outputs");
  intent->add_option("--gt", a.annotations_path, "the episode's annotations.json (steps, state_keyframes)")->required();
  intent->add_option("--pred", a.intent_path, "intent log (JSON Lines)")->required();
  intent->add_flag("--json", a.json, "machine-readable output");

  auto* plot = app.add_subcommand("plot", "draw GT and predicted timelines, one row per track");
  plot->add_option("--gt", a.gt_path, "ground truth: a track or annotations.json")->required();
  plot->add_option("--pred", a.plot_preds, "prediction track (repeatable)")->required();
  plot->add_option("-o,--output", a.plot_output, "figure to write (.svg or .png)")->required();
  plot->add_option("--title", a.plot_title, "figure title");

  auto* batch = app.add_subcommand("batch", "score RUNS_DIR/<configuration>/<episode>/ into a markdown report");
  batch->add_option("runs_dir", a.runs_dir, "directory of runs")->required();
  batch->add_option("-o,--output", a.report_path, "report to write (markdown)")->required();
  add_params(*batch, a.params);

  auto* study = app.add_subcommand("study", "run a study file's conditions on its episodes; markdown tables and plots");
  study->add_option("study", a.study_path, "study file (JSON, docs/evaluation.md#studies)")->required();
  study->add_option("--out", a.study_out, "directory for the runs (OUT/<table>/<row>/<episode>/) and the plots")
      ->required();
  study->add_option("--model-cache", a.study_cache, "replay model conditions from this record/replay cache");
  study->add_option("-o,--output", a.report_path, "also write the report (markdown) to this file");
  study->add_option("--plugin-path", a.plugin_paths, "extra plugin directory (repeatable)")
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  auto* exporter = app.add_subcommand("export", "write episodes as another dataset format");
  exporter->require_subcommand(1);
  auto* lerobot = exporter->add_subcommand("lerobot", "a LeRobot v3.0 dataset (docs/recording.md, Export)");
  lerobot->add_option("paths", a.export_paths, "EPISODE... OUT: episode folders, then the dataset folder to create")
      ->required()
      ->expected(2, -1);
  lerobot->add_option("--task", a.lerobot.task, "task text of every episode (default: the task folder's name)");
  lerobot->add_option("--parquet-writer", a.lerobot.parquet_writer,
                      "the Parquet writer script (default: $AURA_PARQUET_WRITER, else tools/lerobot-parquet/write_parquet.mjs)");
  lerobot->add_option("--node", a.lerobot.node, "the Node.js executable (default: node on PATH)");
  return {{lerobot, run_export_lerobot}, {score, run_score}, {merge, run_merge},
          {adversaries, run_adversaries}, {intent, run_intent}, {plot, run_plot},
          {batch, run_batch}, {study, run_study}};
}

}  // namespace

int main(int argc, char** argv) {
  std::signal(SIGPIPE, SIG_IGN);  // `aura-eval ... | head` ends quietly; the report files are still written
  spdlog::set_default_logger(spdlog::stderr_color_st("aura-eval"));
  spdlog::set_pattern("aura-eval: %l: %v");

  CLI::App app{"aura-eval: score recorded runs with the A-Score and the baseline metrics"};
  app.require_subcommand(1);
  Args args;
  const auto commands = add_commands(app, args);
  CLI11_PARSE(app, argc, argv);

  try {
    for (const auto& [command, run] : commands)
      if (command->parsed()) run(args);
  } catch (const aura::DiagnosticError& error) {
    for (const auto& diagnostic : error.diagnostics()) std::cerr << "aura-eval: error: " << diagnostic.to_string() << "\n";
    return 2;
  } catch (const std::exception& error) {
    std::cerr << "aura-eval: error: " << error.what() << "\n";
    return 1;
  }
  return 0;
}
