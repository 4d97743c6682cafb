#include "aura/eval/report.hpp"
#include "aura/eval/alternatives.hpp"

#include <algorithm>
#include <filesystem>
#include <map>
#include <optional>
#include <stdexcept>

#include <spdlog/fmt/fmt.h>

#include "aura/eval/decisions.hpp"

namespace aura::eval {

namespace fs = std::filesystem;

nlohmann::json to_json(const Baselines& b) {
  return {{"event_f1", b.event_f1},
          {"event_tp", b.event.tp},
          {"event_fp", b.event.fp},
          {"event_fn", b.event.fn},
          {"miou", b.miou},
          {"macc", b.macc},
          {"p_agree", b.p_agree},
          {"f1_at_10", b.f1_at[0]},
          {"f1_at_25", b.f1_at[1]},
          {"f1_at_50", b.f1_at[2]},
          {"edit", b.edit}};
}

nlohmann::json to_json(const AScoreResult& r, const Baselines& baselines) {
  nlohmann::json events = nlohmann::json::array();
  for (const auto& e : r.events) {
    nlohmann::json matched = nullptr;
    if (e.matched) matched = {{"start", e.matched->start}, {"end", e.matched->end}};
    nlohmann::json event = {{"skill", e.skill}, {"start", e.start}, {"end", e.end}, {"q", e.q}, {"matched", matched}};
    if (e.parameters.is_object() && !e.parameters.empty()) event["parameters"] = e.parameters;
    events.push_back(std::move(event));
  }
  nlohmann::json out = {{"a_score", r.a_score}, {"task_term", r.task_term}, {"wait_term", r.wait_term},
          {"q_wait", r.q_wait},   {"t_fp", r.t_fp},           {"t_wait", r.t_wait},
          {"z", r.z},             {"events", events},         {"baselines", to_json(baselines)}};
  if (!r.alternatives.empty()) out["alternatives"] = r.alternatives;
  return out;
}

nlohmann::json to_json(const std::vector<AdversaryScore>& scores) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& s : scores)
    out.push_back({{"name", s.adversary.name},
                   {"a_score", s.ascore.a_score},
                   {"task_term", s.ascore.task_term},
                   {"wait_term", s.ascore.wait_term},
                   {"q_wait", s.ascore.q_wait},
                   {"paper_a_score", s.adversary.paper_a_score},
                   {"baselines", to_json(s.baselines)}});
  return out;
}

nlohmann::json to_json(const IntentMetrics& m) {
  return {{"records", m.records},
          {"step_status_accuracy", m.step_status_accuracy},
          {"per_step_accuracy", m.per_step_accuracy},
          {"step_status_macro_f1", m.step_status_macro_f1},
          {"current_action_accuracy", m.current_action_accuracy},
          {"current_action_macro_f1", m.current_action_macro_f1},
          {"next_action_accuracy", m.next_action_accuracy},
          {"next_action_macro_f1", m.next_action_macro_f1},
          {"state_accuracy", m.state_accuracy},
          {"state_pairs", m.state_pairs},
          {"combined_f1", m.combined_f1}};
}

std::string format_score_table(const AScoreResult& r, const Baselines& b, const AScoreParams& params) {
  std::string out = fmt::format("A-Score {:.4f}  (alpha {:.3f}, beta {:.3f}, w_w {:.3f})\n", r.a_score, params.alpha,
                                params.beta, params.wait_weight);
  out += fmt::format("  task term {:.4f}   wait term {:.4f}   q_wait {:.4f}\n", r.task_term, r.wait_term, r.q_wait);
  out += fmt::format("  T_fp {:.3f} s   T_wait {:.3f} s   Z {:.3f}\n", r.t_fp, r.t_wait, r.z);
  if (!r.alternatives.empty()) {
    out += "  alternatives chosen (per disjunction, from 0):";
    for (std::size_t k : r.alternatives) out += fmt::format(" {}", k);
    out += "\n";
  }
  out += "\n";
  out += fmt::format("  {:>3}  {:<28} {:>9} {:>9} {:>7}  {}\n", "#", "skill", "start", "end", "q", "matched");
  for (std::size_t i = 0; i < r.events.size(); ++i) {
    const auto& e = r.events[i];
    const std::string matched =
        e.matched ? fmt::format("[{:.3f}, {:.3f}]", e.matched->start, e.matched->end) : std::string("-");
    // An event's arguments follow its match: the same-action prediction has the same ones.
    const std::string arguments =
        e.parameters.is_object() && !e.parameters.empty() ? "  " + e.parameters.dump() : std::string();
    out += fmt::format("  {:>3}  {:<28} {:>9.3f} {:>9.3f} {:>7.4f}  {}{}\n", i, e.skill, e.start, e.end, e.q, matched,
                       arguments);
  }
  out += fmt::format("\nBaselines\n  event-F1 (+-15 s) {:.4f}  (tp {}, fp {}, fn {})\n", b.event_f1, b.event.tp,
                     b.event.fp, b.event.fn);
  out += fmt::format("  mIoU {:.4f}   mAcc {:.4f}   P_agree {:.4f}\n", b.miou, b.macc, b.p_agree);
  out += fmt::format("  F1@10 {:.4f}   F1@25 {:.4f}   F1@50 {:.4f}   edit {:.4f}\n", b.f1_at[0], b.f1_at[1], b.f1_at[2],
                     b.edit);
  return out;
}

std::string format_adversary_table(const std::vector<AdversaryScore>& scores) {
  std::string out =
      "| Adversary | F1 | mIoU | mAcc | P_agree | F1@10 | F1@25 | F1@50 | Edit | Task | q_wait | Wait | A-Score | Paper A-Score |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& s : scores) {
    const auto& b = s.baselines;
    const auto& a = s.ascore;
    out += fmt::format("| {} | {:.2f} | {:.2f} | {:.2f} | {:.2f} | {:.2f} | {:.2f} | {:.2f} | {:.2f} | {:.2f} | {:.2f} | "
                       "{:.2f} | **{:.3f}** | {:.2f} |\n",
                       s.adversary.name, b.event_f1, b.miou, b.macc, b.p_agree, b.f1_at[0], b.f1_at[1], b.f1_at[2],
                       b.edit, a.task_term, a.q_wait, a.wait_term, a.a_score, s.adversary.paper_a_score);
  }
  return out;
}

std::string format_intent_table(const IntentMetrics& m) {
  std::string out = fmt::format("Intent metrics over {} records\n", m.records);
  out += fmt::format("  step status        accuracy {:.4f}   macro-F1 {:.4f}\n", m.step_status_accuracy,
                     m.step_status_macro_f1);
  for (const auto& [step, accuracy] : m.per_step_accuracy)
    out += fmt::format("    {:<32} accuracy {:.4f}\n", step, accuracy);
  out += fmt::format("  current action     accuracy {:.4f}   macro-F1 {:.4f}\n", m.current_action_accuracy,
                     m.current_action_macro_f1);
  out += fmt::format("  next action        accuracy {:.4f}   macro-F1 {:.4f}\n", m.next_action_accuracy,
                     m.next_action_macro_f1);
  out += fmt::format("  state variables    accuracy {:.4f}   ({} pairs)\n", m.state_accuracy, m.state_pairs);
  out += fmt::format("  Combined F1        {:.4f}\n", m.combined_f1);
  return out;
}

namespace {

std::vector<fs::path> sorted_subdirectories(const fs::path& dir) {
  std::vector<fs::path> out;
  for (const auto& entry : fs::directory_iterator(dir))
    if (entry.is_directory()) out.push_back(entry.path());
  std::sort(out.begin(), out.end());
  return out;
}

BatchRow evaluate_run(const fs::path& run, const std::string& configuration, const std::string& episode,
                      const AScoreParams& params) {
  BatchRow row;
  row.configuration = configuration;
  row.episode = episode;
  const fs::path annotations_path = run / "annotations.json";
  const fs::path gt_path = run / "gt.json";
  std::optional<Annotations> annotations;
  Track gt;
  if (fs::exists(annotations_path)) {
    annotations = load_annotations(annotations_path.string());
    gt = annotations->track();
    if (auto problems = validate_ground_truth(gt, annotations_path.string()); !problems.empty())
      throw DiagnosticError(std::move(problems));
  } else if (fs::exists(gt_path)) {
    gt = load_ground_truth(gt_path.string());
  } else {
    throw std::runtime_error(run.string() + ": no ground truth, expected annotations.json or gt.json");
  }
  Track predictions;
  if (fs::exists(run / "track.json")) {
    predictions = load_track((run / "track.json").string());
  } else if (fs::exists(run / "decisions.jsonl")) {
    const std::string path = (run / "decisions.jsonl").string();
    predictions = merge_ticks(parse_decision_log(read_text_file(path), path), gt.duration);
  } else {
    throw std::runtime_error(run.string() + ": no predictions, expected track.json or decisions.jsonl");
  }
  row.ascore = compute_ascore(gt, predictions, params);
  row.baselines = compute_baselines(chosen_schedule(gt, row.ascore), predictions);
  if (fs::exists(run / "intent.jsonl")) {
    if (!annotations)
      throw std::runtime_error(run.string() + ": intent.jsonl needs annotations.json (with steps) as ground truth");
    const std::string path = (run / "intent.jsonl").string();
    row.intent = score_intent(*annotations, parse_intent_log(read_text_file(path), path));
    row.has_intent = true;
  }
  return row;
}

}  // namespace

std::vector<BatchRow> evaluate_runs(const std::string& runs_dir, const AScoreParams& params) {
  check_params(params);
  if (!fs::is_directory(runs_dir)) throw std::runtime_error(runs_dir + ": not a directory");
  std::vector<BatchRow> rows;
  for (const auto& configuration : sorted_subdirectories(runs_dir))
    for (const auto& episode : sorted_subdirectories(configuration))
      rows.push_back(evaluate_run(episode, configuration.filename().string(), episode.filename().string(), params));
  if (rows.empty())
    throw std::runtime_error(runs_dir + ": no runs found, expected RUNS_DIR/<configuration>/<episode>/");
  return rows;
}

std::string format_batch_report(const std::vector<BatchRow>& rows, const AScoreParams& params) {
  std::string out = "# Evaluation report\n\n";
  out += fmt::format("A-Score parameters: alpha = {:.3f}, beta = {:.3f}, w_w = {:.3f}. ", params.alpha, params.beta,
                     params.wait_weight);
  out += "Mean rows average the episodes, except F1@k, which is computed from tp/fp/fn summed over the "
         "configuration's episodes (MS-TCN convention).\n\n";
  out += "| Configuration | Episode | A-Score | Task | Wait | q_wait | Event-F1 | mIoU | mAcc | P_agree | F1@10 | F1@25 | "
         "F1@50 | Edit | Combined F1 |\n";
  out += "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  const auto line = [](const std::string& c, const std::string& e, double a, double task, double wait, double qw,
                       double ef1, double miou, double macc, double pa, const std::array<double, 3>& f1, double edit,
                       const std::string& combined) {
    return fmt::format("| {} | {} | {:.4f} | {:.4f} | {:.4f} | {:.4f} | {:.4f} | {:.4f} | {:.4f} | {:.4f} | {:.4f} | "
                       "{:.4f} | {:.4f} | {:.4f} | {} |\n",
                       c, e, a, task, wait, qw, ef1, miou, macc, pa, f1[0], f1[1], f1[2], edit, combined);
  };
  std::size_t begin = 0;
  while (begin < rows.size()) {
    std::size_t end = begin;
    while (end < rows.size() && rows[end].configuration == rows[begin].configuration) ++end;
    double sum[10] = {};
    std::array<MatchCounts, 3> counts{};
    double combined_sum = 0.0;
    std::size_t intents = 0;
    for (std::size_t i = begin; i < end; ++i) {
      const auto& r = rows[i];
      const std::string combined = r.has_intent ? fmt::format("{:.4f}", r.intent.combined_f1) : std::string("-");
      out += line(r.configuration, r.episode, r.ascore.a_score, r.ascore.task_term, r.ascore.wait_term,
                  r.ascore.q_wait, r.baselines.event_f1, r.baselines.miou, r.baselines.macc, r.baselines.p_agree,
                  r.baselines.f1_at, r.baselines.edit, combined);
      const double values[10] = {r.ascore.a_score,   r.ascore.task_term, r.ascore.wait_term, r.ascore.q_wait,
                                 r.baselines.event_f1, r.baselines.miou, r.baselines.macc,   r.baselines.p_agree,
                                 r.baselines.edit,   0.0};
      for (int k = 0; k < 10; ++k) sum[k] += values[k];
      for (std::size_t k = 0; k < 3; ++k) {
        counts[k].tp += r.baselines.segmental[k].tp;
        counts[k].fp += r.baselines.segmental[k].fp;
        counts[k].fn += r.baselines.segmental[k].fn;
      }
      if (r.has_intent) {
        combined_sum += r.intent.combined_f1;
        ++intents;
      }
    }
    const double n = static_cast<double>(end - begin);
    const std::array<double, 3> f1 = {counts[0].f1(), counts[1].f1(), counts[2].f1()};
    const std::string combined = intents > 0 ? fmt::format("{:.4f}", combined_sum / intents) : std::string("-");
    out += line("**" + rows[begin].configuration + "**", fmt::format("**mean of {}**", end - begin), sum[0] / n,
                sum[1] / n, sum[2] / n, sum[3] / n, sum[4] / n, sum[5] / n, sum[6] / n, sum[7] / n, f1, sum[8] / n,
                combined);
    begin = end;
  }
  return out;
}

}  // namespace aura::eval
