// Running a study's conditions (aura/host/study_run.hpp).
#include "aura/host/study_run.hpp"

#include <fstream>
#include <sstream>
#include <variant>

#include <spdlog/fmt/fmt.h>

#include "aura/eval/ascore.hpp"
#include "aura/eval/intent.hpp"
#include "aura/eval/track.hpp"
#include "aura/host/host_run.hpp"
#include "aura/task/loader.hpp"

namespace aura::host {

namespace fs = std::filesystem;
using eval::IntentSource;
using eval::Memory;
using eval::StudyCell;

namespace {

// The episode's profile as the conditions see it: its monitors, or why it did not load.
struct Profile {
  std::vector<task::PluginUse> monitors;
  std::string error;
  bool has_perception() const {
    for (const auto& m : monitors)
      if (is_perception(m)) return true;
    return false;
  }
  // What reports object locations: the camera's perception monitor, or a simulator's poses.
  static bool is_perception(const task::PluginUse& m) { return m.plugin == "perception" || m.plugin == "sim_poses"; }
  const task::PluginUse* find(const std::string& plugin) const {
    for (const auto& m : monitors)
      if (m.plugin == plugin) return &m;
    return nullptr;
  }
};

Profile load_profile(const eval::StudyEpisode& episode) {
  Profile profile;
  try {
    task::LoadOptions load;
    load.overrides = episode.set;
    profile.monitors = task::load_task(episode.task, load).profile.workflow.monitors;
  } catch (const std::exception& e) {
    profile.error = fmt::format("the task does not load: {}", e.what());
  }
  return profile;
}

struct Condition {
  IntentSource intent;
  Memory memory = Memory::none;
  bool perception = true;
  std::optional<double> latency_s;  // a latency row
};

// A run's options, or the cell it is instead (n/a or skipped, with the reason).
using Plan = std::variant<HostRunOptions, StudyCell>;

StudyCell cell(StudyCell::Status status, std::string reason) {
  StudyCell c;
  c.status = status;
  c.reason = std::move(reason);
  return c;
}

const char* plugin_of(IntentSource source) {
  switch (source) {
    case IntentSource::perception: return "observed_progress";
    case IntentSource::model: return "intent";
    default: return "replay";
  }
}

// The step-state monitor's overrides for the chosen source (after every other is off).
void choose_source(const eval::Study& study, const Condition& c, const std::string& name, std::vector<std::string>& set) {
  const std::string at = fmt::format("workflow_config.monitors.{}", name);
  set.push_back(at + ".enabled=true");
  if (c.intent == IntentSource::oracle || c.intent == IntentSource::noisy) set.push_back(at + ".config.from=events");
  const nlohmann::json noisy = c.intent != IntentSource::noisy ? nlohmann::json::object()
                              : study.noisy.empty()           ? nlohmann::json::parse(kNoisyReplayConfig)
                                                              : study.noisy;
  for (const auto& [key, value] : noisy.items()) set.push_back(fmt::format("{}.config.{}={}", at, key, value.dump()));
  if (c.intent == IntentSource::model) {
    set.push_back(fmt::format("{}.config.previous_state={}", at, to_string(c.memory)));
    set.push_back(fmt::format("{}.config.include_perception={}", at, c.perception ? "true" : "false"));
  }
  if (c.latency_s) {
    set.push_back(at + ".slow=true");
    set.push_back(fmt::format("{}.config.latency_s={}", at, *c.latency_s));
  }
}

Plan plan(const eval::Study& study, const eval::StudyEpisode& episode, const Profile& profile, const Condition& c,
          const StudyRunOptions& options) {
  if (!profile.error.empty()) return cell(StudyCell::Status::failed, profile.error);
  if (c.intent != IntentSource::model && c.memory != Memory::none)
    return cell(StudyCell::Status::not_applicable,
                "a model-free intent source keeps no previous state (previous-state memory is the model's prompt)");
  const task::PluginUse* monitor = profile.find(plugin_of(c.intent));
  if (!monitor)
    return cell(StudyCell::Status::not_applicable,
                fmt::format("the task's profile has no {} monitor", plugin_of(c.intent)));
  if (c.perception && !profile.has_perception())
    return cell(StudyCell::Status::not_applicable,
                "the task's profile has no perception (or sim_poses) monitor to switch on");
  if (c.intent == IntentSource::model && !options.model_cache)
    return cell(StudyCell::Status::skipped, "needs a model: no --model-cache with its recorded answers was given");
  HostRunOptions o;
  o.task_dir = episode.task;
  o.plugin_paths = options.plugin_paths;
  o.overrides = episode.set;
  for (const auto& m : profile.monitors) {
    const bool step_state = m.plugin == "intent" || m.plugin == "replay" || m.plugin == "observed_progress";
    if ((step_state || (Profile::is_perception(m) && !c.perception)) && m.enabled)
      o.overrides.push_back(fmt::format("workflow_config.monitors.{}.enabled=false", m.name));
  }
  // Latency rows study the intent monitor's latency alone: every other slow monitor is made
  // fast, which offline only drops its latency_s requirement (blocking awaits slow and fast
  // calls alike, at the same every_s).
  if (c.latency_s)
    for (const auto& m : profile.monitors)
      if (m.name != monitor->name && m.enabled && m.slow.value_or(false) && (c.perception || !Profile::is_perception(m)))
        o.overrides.push_back(fmt::format("workflow_config.monitors.{}.slow=false", m.name));
  choose_source(study, c, monitor->name, o.overrides);
  if (c.intent == IntentSource::model) {
    o.model_cache = options.model_cache;
    o.model_cache_mode = "replay";
  }
  o.intent_source = to_string(c.intent);
  o.run.source = episode.source;
  o.run.clock = c.latency_s ? runtime::ClockMode::offline_latency : runtime::ClockMode::offline_blocking;
  return o;
}

// The last "error: ..." line of a run's console output.
std::string run_error(const fs::path& log) {
  std::ifstream in(log);
  std::string line, last = fmt::format("the run failed (see {})", log.string());
  while (std::getline(in, line))
    if (line.rfind("error: ", 0) == 0) last = line.substr(7);
  return last;
}

StudyCell run_and_score(HostRunOptions o, const eval::StudyEpisode& episode, const fs::path& dir) {
  fs::remove_all(dir);
  fs::create_directories(dir);
  o.run.out_dir = dir;
  const fs::path log = dir / "run.log";
  int rc = 0;
  {
    std::ofstream out(log);
    rc = run_task(o, out, out);
  }
  if (rc != 0) return cell(StudyCell::Status::failed, run_error(log));
  StudyCell c;
  try {
    const eval::Annotations annotations = eval::load_annotations((fs::path(episode.source) / "annotations.json").string());
    const eval::AScoreResult score =
        eval::compute_ascore(annotations.track(), eval::load_track((dir / "predicted_track.json").string()));
    c.a_score = score.a_score;
    c.task_term = score.task_term;
    c.wait_term = score.wait_term;
    if (fs::exists(dir / "intent.jsonl")) {
      const std::string path = (dir / "intent.jsonl").string();
      c.intent_f1 = eval::score_intent(annotations, eval::parse_intent_log(eval::read_text_file(path), path)).combined_f1;
    }
  } catch (const std::exception& e) {
    return cell(StudyCell::Status::failed, fmt::format("not scored: {}", e.what()));
  }
  return c;
}

std::string row_folder(const eval::StudyTable& table, const Condition& c) {
  if (c.latency_s) return fmt::format("{}-{:g}s", to_string(c.intent), *c.latency_s);
  (void)table;
  return fmt::format("{}-{}-perception_{}", to_string(c.intent), to_string(c.memory), c.perception ? "on" : "off");
}

std::vector<Condition> conditions(const eval::StudyTable& table) {
  std::vector<Condition> out;
  for (IntentSource intent : table.intent) {
    if (table.kind == eval::StudyTable::Kind::latency) {
      for (double l : table.latency_s) out.push_back({intent, Memory::none, true, l});
      continue;
    }
    for (Memory memory : table.previous_state)
      for (bool perception : table.perception) out.push_back({intent, memory, perception, std::nullopt});
  }
  return out;
}

}  // namespace

std::vector<eval::StudyTableResult> run_study(const eval::Study& study, const StudyRunOptions& options,
                                              std::ostream& progress) {
  std::vector<Profile> profiles;
  for (const auto& episode : study.episodes) profiles.push_back(load_profile(episode));
  std::vector<eval::StudyTableResult> results;
  for (const auto& table : study.tables) {
    eval::StudyTableResult result{&table, {}};
    std::size_t skipped = 0;
    for (const Condition& c : conditions(table)) {
      eval::StudyRow row{c.intent, c.memory, c.perception, c.latency_s.value_or(0.0), {}};
      for (std::size_t e = 0; e < study.episodes.size(); ++e) {
        Plan p = plan(study, study.episodes[e], profiles[e], c, options);
        if (auto* done = std::get_if<StudyCell>(&p)) {
          if (done->status == StudyCell::Status::skipped) ++skipped;
          row.cells.push_back(std::move(*done));
          continue;
        }
        const fs::path dir = options.out_dir / table.name / row_folder(table, c) / study.episodes[e].name;
        row.cells.push_back(run_and_score(std::get<HostRunOptions>(std::move(p)), study.episodes[e], dir));
        const StudyCell& last = row.cells.back();
        progress << "study: " << table.name << " " << row_folder(table, c) << " " << study.episodes[e].name << ": "
                 << (last.status == StudyCell::Status::ok ? fmt::format("A-Score {:.3f}", last.a_score)
                                                          : fmt::format("failed: {}", last.reason))
                 << "\n";
      }
      result.rows.push_back(std::move(row));
    }
    if (skipped > 0)
      progress << "study: " << table.name << ": skipped " << skipped
               << " model run(s): they need a model's recorded answers; pass --model-cache DIR\n";
    results.push_back(std::move(result));
  }
  return results;
}

std::string study_report(const eval::Study& study, const std::vector<eval::StudyTableResult>& results,
                         const StudyRunOptions& options) {
  std::string out = fmt::format("## {}\n\n", study.title);
  out += "Episodes:";
  for (std::size_t i = 0; i < study.episodes.size(); ++i)
    out += fmt::format("{} {} (`{}`)", i > 0 ? "," : "", study.episodes[i].name,
                       fs::path(study.episodes[i].source).filename().string());
  out += ". Each cell is one offline run's A-Score against the episode's interventions (alpha = beta = 1, "
         "w_w = 0.6); Mean is over the episodes that ran, in bold when all did.\n\n";
  for (const auto& result : results) {
    out += eval::format_study_table(study, result) + "\n";
    if (!result.table->plot.empty()) {
      const fs::path png = options.out_dir / result.table->plot;
      eval::write_latency_plot(study, result, png.string());
      out += fmt::format("Plot: `{}`.\n\n", result.table->plot);
    }
  }
  return out;
}

}  // namespace aura::host
