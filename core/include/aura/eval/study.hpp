// aura/eval/study.hpp -- a study file (`aura-eval study FILE`, docs/evaluation.md#studies):
// the paper's ablations as one batch of offline runs on recorded episodes, and the
// markdown tables and latency plot of their results.
//
// This header is the format and the rendering only; running the conditions needs the host
// (aura/host/study_run.hpp). load_study validates a file against kStudySchema and the
// rules the schema cannot say (unique names, a plot only on a latency table), and throws
// aura::DiagnosticError with every problem, each "<file>: <JSON pointer>: <what>".
// Relative paths in a study are resolved against the study file's folder.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace aura::eval {

// The intent sources a study can ask for (docs/intent.md): observed_progress from the
// frames, the replay monitor with the study's noise, the clean replay (the paper's
// "Ground Truth (skip Intent Monitor)"), and the model-driven intent monitor.
enum class IntentSource { perception, noisy, oracle, model };
const char* to_string(IntentSource source);
// The intent monitor's previous-state memory (its config "previous_state").
enum class Memory { none, self, ground_truth };
const char* to_string(Memory memory);

struct StudyEpisode {
  std::string name;    // the column heading
  std::string task;    // resolved task folder
  std::string source;  // resolved episode folder
  std::vector<std::string> set;  // --set overrides of every run on it
};

struct StudyTable {
  enum class Kind { ablation, latency };
  Kind kind = Kind::ablation;
  std::string name;   // the runs' folder under --out, and the table's anchor
  std::string title;
  std::vector<IntentSource> intent;
  std::vector<Memory> previous_state = {Memory::none};  // ablation
  std::vector<bool> perception = {true};                // ablation
  std::vector<double> latency_s;                        // latency
  std::string plot;  // latency: a PNG written under --out ("" = none)
};

struct Study {
  std::string file;  // as given
  std::string title;
  std::vector<StudyEpisode> episodes;
  nlohmann::json noisy = nlohmann::json::object();  // the replay monitor's config for "noisy"
  std::vector<StudyTable> tables;
};

extern const char* const kStudySchema;

Study parse_study(const nlohmann::json& document, const std::string& file, const std::string& base_dir);
Study load_study(const std::string& path);

// One condition of a table, on one episode.
struct StudyCell {
  enum class Status { ok, not_applicable, skipped, failed };
  Status status = Status::ok;
  std::string reason;  // n/a, skipped or failed: why
  double a_score = 0.0, task_term = 0.0, wait_term = 0.0;
  std::optional<double> intent_f1;  // Combined F1 of intent.jsonl, when the run wrote one
};

// One row: a condition across the study's episodes (cells in episode order).
struct StudyRow {
  IntentSource intent = IntentSource::perception;
  Memory memory = Memory::none;
  bool perception = true;
  double latency_s = 0.0;
  std::vector<StudyCell> cells;
};

struct StudyTableResult {
  const StudyTable* table = nullptr;
  std::vector<StudyRow> rows;
};

// The table as markdown, with the n/a, skipped and failed reasons listed under it. Fixed
// precision, so identical runs give identical text.
std::string format_study_table(const Study& study, const StudyTableResult& result);
// A-Score (mean over the episodes that ran) against latency, one line per intent source,
// as a PNG (OpenCV). Throws std::runtime_error when the file cannot be written.
void write_latency_plot(const Study& study, const StudyTableResult& result, const std::string& path);

}  // namespace aura::eval
