// aura/host/study_run.hpp -- runs a study (aura/eval/study.hpp): every condition of every
// table on every episode, one offline run each through run_task, then scores it.
//
// A condition becomes --set overrides of the episode's task profile: every step-state
// monitor (plugins intent, replay, observed_progress) is switched off and the chosen one on
// (perception: observed_progress; oracle: replay from the source's step_state events;
// noisy: the same with the study's "noisy" config merged in; model: the intent monitor with
// config previous_state and include_perception); perception off switches the profile's
// perception monitors off. A latency row runs with --offline latency, the chosen monitor
// slow with config latency_s. A condition the profile or the source cannot express is a
// cell "n/a" with the reason (no such monitor; previous-state memory for a model-free
// source); a model condition without a model cache is "skipped". Runs go to
// OUT/<table>/<row>/<episode>/ with the run's console output in run.log; a run that fails
// is a "failed" cell with the run's error, and the study goes on.
#pragma once

#include <filesystem>
#include <optional>
#include <ostream>
#include <vector>

#include "aura/eval/study.hpp"

namespace aura::host {

struct StudyRunOptions {
  std::filesystem::path out_dir;
  std::optional<std::filesystem::path> model_cache;  // recorded answers (replayed); none: model rows skipped
  std::vector<std::filesystem::path> plugin_paths;
};

// Every table's rows, in the order the study lists them. Writes one progress line per run
// and one line per table whose model conditions were skipped to `progress`.
std::vector<eval::StudyTableResult> run_study(const eval::Study& study, const StudyRunOptions& options,
                                              std::ostream& progress);

// The study's report: a heading, what the runs were, each table (format_study_table). Writes
// each latency table's plot under out_dir.
std::string study_report(const eval::Study& study, const std::vector<eval::StudyTableResult>& results,
                         const StudyRunOptions& options);

}  // namespace aura::host
