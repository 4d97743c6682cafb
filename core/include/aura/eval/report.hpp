// aura/eval/report.hpp -- machine (JSON) and human (fixed-width table, markdown) renderings
// of scores, shared by aura-eval and the tests. Floats in tables use fixed precision so
// the output is byte-for-byte reproducible; JSON carries full precision.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "aura/eval/adversaries.hpp"
#include "aura/eval/ascore.hpp"
#include "aura/eval/baselines.hpp"
#include "aura/eval/intent.hpp"

namespace aura::eval {

nlohmann::json to_json(const Baselines& baselines);
nlohmann::json to_json(const AScoreResult& result, const Baselines& baselines);
nlohmann::json to_json(const std::vector<AdversaryScore>& scores);
nlohmann::json to_json(const IntentMetrics& metrics);

std::string format_score_table(const AScoreResult& result, const Baselines& baselines,
                               const AScoreParams& params);
// Markdown table: every metric per adversary beside the paper's A-Score column.
std::string format_adversary_table(const std::vector<AdversaryScore>& scores);
std::string format_intent_table(const IntentMetrics& metrics);

// Batch evaluation over RUNS_DIR/<configuration>/<episode>/ (layout in docs/evaluation.md).
struct BatchRow {
  std::string configuration;
  std::string episode;
  AScoreResult ascore;
  Baselines baselines;
  bool has_intent = false;
  IntentMetrics intent;
};

// Throws DiagnosticError / std::runtime_error naming the offending run directory.
std::vector<BatchRow> evaluate_runs(const std::string& runs_dir, const AScoreParams& params);
std::string format_batch_report(const std::vector<BatchRow>& rows, const AScoreParams& params);

}  // namespace aura::eval
