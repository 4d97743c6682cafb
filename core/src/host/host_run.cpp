#include "aura/host/host_run.hpp"

#include <poll.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <future>
#include <list>
#include <memory>
#include <mutex>
#include <sstream>
#include <thread>

#include <spdlog/spdlog.h>

#include "aura/eval/ascore.hpp"
#include "aura/eval/plot.hpp"
#include "aura/eval/track.hpp"
#include "aura/host/console.hpp"
#include "aura/host/mqtt_commands.hpp"
#include "aura/host/spacemouse_bridge.hpp"
#include "aura/host/task_check.hpp"
#include "aura/host/task_motions.hpp"
#include "aura/host/task_report.hpp"
#include "aura/model/chat_client.hpp"
#include "aura/model/endpoint_config.hpp"
#include "aura/model/errors.hpp"
#include "aura/model/model_service.hpp"
#include "aura/model/response_cache.hpp"
#include "aura/plugin/host_services.hpp"
#include "aura/plugin/registry.hpp"
#include "aura/plugin/task_plugins.hpp"
#include "aura/plugin/search_path.hpp"
#include "aura/runtime/operator_commands.hpp"
#include "aura/runtime/runtime.hpp"
#include "aura/source/registry.hpp"
#include "aura/task/loader.hpp"
#include "aura/task/owners.hpp"
#include "aura/twin/source.hpp"
#include "record_run.hpp"

namespace aura::host {

using runtime::Command;
using runtime::CommandResult;
using runtime::OperatorLineError;
using runtime::RunOptions;
using runtime::RunResult;
using runtime::Runtime;
using runtime::RuntimeControl;
using runtime::StopRobot;
using runtime::Utterance;

namespace {

void print_diagnostics(const DiagnosticError& e, std::ostream& err) {
  for (const auto& d : e.diagnostics()) err << "error: " << d.to_string() << "\n";
  err << e.diagnostics().size() << " error(s); nothing was run\n";
}

// What this run is made of, said once at the start (which parts are real, which simulated).
void print_setup(const task::Task& task, const RunOptions& run, bool model, std::ostream& out) {
  out << "aura-host: task " << task.name << " (" << task.dir.string() << ")\n";
  out << "  source:    " << run.source << "  [clock: " << to_string(run.clock);
  if (run.pace_speed > 0) out << ", paced at " << run.pace_speed << "x real time";
  out << "]\n";
  if (run.source == "twin" || run.source.rfind("twin:", 0) == 0)
    out << "             [simulated: the workspace twin renders the camera view and acts the human out "
           "(tasks/" << task.dir.filename().string() << "/twin.json, docs/twin.md)]\n";
  for (const auto& use : task.profile.workflow.monitors)
    out << "  monitor:   " << use.name << " (plugin " << use.plugin << ")" << (use.enabled ? "" : "  [disabled]") << "\n";
  if (const auto& engine = task.profile.workflow.decision_engine)
    out << "  engine:    " << engine->plugin << " (mode " << engine->mode << ")" << (engine->enabled ? "" : "  [disabled]")
        << "\n";
  for (const auto& use : task.profile.workflow.skill_executors)
    out << "  executor:  " << use.name << " (plugin " << use.plugin << ")"
        << (use.config.value("backend", nlohmann::json("sim")) == "sim" ? "  [simulated robot]" : "") << "\n";
  out << "  model:     " << (model ? "endpoints from the profile" : "none configured (host model service off)") << "\n";
  if (const auto missing = missing_step_states(step_state_sources(task)))
    out << "  warning:   " << *missing << "\n";
}

std::optional<eval::Annotations> load_annotations(const std::optional<std::filesystem::path>& file) {
  if (!file) return std::nullopt;
  try {
    return eval::load_annotations(file->string());
  } catch (const std::exception& e) {
    spdlog::warn("annotations {} not scored: {}", file->string(), e.what());
    return std::nullopt;
  }
}

void print_result(const RunResult& result, std::ostream& out) {
  const auto& s = result.summary;
  out << "\nrun ended: " << result.stopped_by << (result.error.empty() ? "" : " (" + result.error + ")") << ", "
      << result.cycles << " cycles, " << s["media_duration_s"].get<double>() << " s of media\n";
  out << "decisions:";
  for (const auto& [type, n] : s["decisions"]["by_type"].items()) out << " " << type << "=" << n.get<long>();
  out << "\nskills run: " << s["skills"].size() << "\n";
  for (const auto& run : s["skills"]) {
    char line[256];
    std::snprintf(line, sizeof line, "  %-32s %8.2f .. %8.2f s  %s\n", run["skill"].get<std::string>().c_str(),
                  run["start"].get<double>(), run["end"].get<double>(), run["state"].get<std::string>().c_str());
    out << line;
  }
  if (!s["degraded_monitors"].empty()) out << "degraded monitors: " << s["degraded_monitors"].dump() << "\n";
}

void print_ascore(const RunResult& result, const eval::Annotations& gt, const std::string& against,
                  const std::optional<std::filesystem::path>& out_dir, std::ostream& out) {
  eval::Track predicted{gt.duration, {}};
  for (const auto& run : result.summary["skills"]) {
    const double start = run["start"], end = run["end"];
    if (end > start) predicted.events.push_back({run["skill"], start, end, run.value("parameters", nlohmann::json())});
  }
  try {
    predicted = eval::normalize_predictions(predicted, gt.duration);
    const auto score = eval::compute_ascore(gt.track(), predicted);
    char line[200];
    std::snprintf(line, sizeof line, "A-Score vs %s: %.3f (task %.3f, wait %.3f)\n", against.c_str(), score.a_score,
                  score.task_term, score.wait_term);
    out << line;
    if (out_dir) {
      const auto png = *out_dir / "timeline.png";
      eval::write_timeline({{"expert", gt.track()}, {"this run", predicted}}, "interventions: " + against, png.string());
      out << "timeline: " << png.string() << "\n";
    }
  } catch (const std::exception& e) {
    out << "A-Score not computed: " << e.what() << "\n";
  }
}

std::string join_names(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& name : names) out += (out.empty() ? "" : ", ") + name;
  return out;
}

// summary.json's "intent_source": the default run's choice, else the profile's step-state
// monitors ("profile: replay").
void record_intent_source(RunResult& result, const HostRunOptions& options, const task::Task& task) {
  std::string source = options.intent_source;
  if (source.empty()) {
    const auto enabled = step_state_sources(task).enabled;
    source = "profile: " + (enabled.empty() ? std::string("none") : join_names(enabled));
  }
  result.summary["intent_source"] = source;
  if (!options.run.out_dir) return;
  const auto file = *options.run.out_dir / "summary.json";
  std::ifstream in(file);
  if (!in) return;
  nlohmann::json summary = nlohmann::json::parse(in, nullptr, false);
  in.close();
  if (summary.is_discarded() || !summary.is_object()) return;
  summary["intent_source"] = source;
  std::ofstream(file) << summary.dump(2) << "\n";
}

// The ground truth to score against: the source's own (the twin's expert track, also written
// to annotations.json in the output folder) or the episode's annotations.json.
void score(const RunResult& result, const RunOptions& run, std::ostream& out) {
  if (result.ground_truth) {
    try {
      const eval::Annotations gt = eval::parse_annotations(*result.ground_truth, "twin");
      if (run.out_dir) {
        std::ofstream file(*run.out_dir / "annotations.json");
        file << result.ground_truth->dump(2) << "\n";
      }
      print_ascore(result, gt, "the twin's expert track", run.out_dir, out);
    } catch (const std::exception& e) {
      out << "A-Score not computed: " << e.what() << "\n";
    }
    return;
  }
  if (auto gt = load_annotations(result.annotations)) print_ascore(result, *gt, "the episode's interventions", run.out_dir, out);
}

// aura-host --stdin: one utterance or operator command (operator_commands.hpp) a line from
// standard input, on its own thread, until EOF or the run ends. Lines are trimmed; empty
// ones are skipped; one over the API's limit of 2,000 bytes is refused with a warning. A
// command's outcome is logged when the cycle has carried it out.
class StdinUtterances {
 public:
  explicit StdinUtterances(RuntimeControl& control) : control_(control), thread_([this] { run(); }) {}
  ~StdinUtterances() {
    stop_.store(true);
    thread_.join();
  }
  StdinUtterances(const StdinUtterances&) = delete;
  StdinUtterances& operator=(const StdinUtterances&) = delete;

 private:
  static constexpr std::size_t kMaxLine = 2000;

  void submit(std::string line) {
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos) return;
    line = line.substr(first, line.find_last_not_of(" \t\r") - first + 1);
    if (line.size() > kMaxLine) {
      spdlog::warn("stdin: a line of {} bytes refused; at most {} are accepted", line.size(), kMaxLine);
      return;
    }
    auto parsed = runtime::parse_operator_line(line, "stdin");
    if (auto* error = std::get_if<OperatorLineError>(&parsed)) {
      spdlog::error("stdin: {}", error->message);
      return;
    }
    Command& command = std::get<Command>(parsed);
    if (std::holds_alternative<Utterance>(command)) {
      spdlog::info("stdin: utterance \"{}\"", std::get<Utterance>(command).text);
      control_.submit(std::move(command));
      return;
    }
    if (std::holds_alternative<StopRobot>(command)) {
      // A stop is not queued behind the cycle: it reaches the executor from this thread.
      const CommandResult result = control_.stop_now("stdin", "/stop on standard input");
      (result.ok ? spdlog::info("stdin: /stop: {}", result.message) : spdlog::error("stdin: /stop: {}", result.message));
      return;
    }
    spdlog::info("stdin: operator command {}", line);
    pending_.push_back({std::move(line), control_.submit(std::move(command))});
  }

  // Logs the outcome of each command the cycle has carried out.
  void report() {
    for (auto it = pending_.begin(); it != pending_.end();) {
      if (it->second.wait_for(std::chrono::seconds(0)) != std::future_status::ready) {
        ++it;
        continue;
      }
      const CommandResult result = it->second.get();
      if (result.ok) spdlog::info("stdin: {}: {}", it->first, result.message);
      else spdlog::error("stdin: {}: {}: {}", it->first, result.code, result.message);
      it = pending_.erase(it);
    }
  }

  void run() {
    std::string pending;
    char chunk[4096];
    while (!stop_.load()) {
      report();
      pollfd p{STDIN_FILENO, POLLIN, 0};
      const int ready = ::poll(&p, 1, 100);
      if (ready < 0 && errno != EINTR) {
        spdlog::error("stdin: poll failed: {}; no more utterances are read", std::strerror(errno));
        return;
      }
      if (ready <= 0) continue;
      const ssize_t n = ::read(STDIN_FILENO, chunk, sizeof chunk);
      if (n < 0) {
        if (errno == EINTR || errno == EAGAIN) continue;
        spdlog::error("stdin: read failed: {}; no more utterances are read", std::strerror(errno));
        return;
      }
      if (n == 0) {
        submit(std::move(pending));
        spdlog::info("stdin: end of input; the run goes on");
        while (!pending_.empty() && !stop_.load()) {  // the outcomes of the last commands
          std::this_thread::sleep_for(std::chrono::milliseconds(50));
          report();
        }
        return;
      }
      pending.append(chunk, static_cast<std::size_t>(n));
      for (std::size_t end; (end = pending.find('\n')) != std::string::npos;) {
        submit(pending.substr(0, end));
        pending.erase(0, end + 1);
      }
      if (pending.size() > 16 * kMaxLine) {
        spdlog::warn("stdin: {} bytes without a newline dropped", pending.size());
        pending.clear();
      }
    }
  }

  RuntimeControl& control_;
  std::list<std::pair<std::string, std::future<CommandResult>>> pending_;  // commands and their outcomes
  std::atomic<bool> stop_{false};
  std::thread thread_;  // last: starts once the rest is built
};

std::optional<task::Task> load(const HostRunOptions& options, std::ostream& err) {
  task::LoadOptions load;
  load.profile = options.profile;
  load.overrides = options.overrides;
  if (!options.mode.empty()) load.overrides.push_back("workflow_config.decision_engine.mode=" + options.mode);
  try {
    return task::load_task(options.task_dir, load);
  } catch (const DiagnosticError& e) {
    print_diagnostics(e, err);
    return std::nullopt;
  }
}

// What --check finds beyond the loader: every program through the .prog parser, twin.json,
// and the step states a run needs (task_check.hpp); one line per problem.
std::vector<std::string> task_errors(const task::Task& task, const HostRunOptions& options, std::ostream& out) {
  std::vector<std::string> errors;
  for (const auto& d : check_task_programs(task)) errors.push_back(d.to_string());
  out << "  programs: " << (errors.empty() ? "all parse" : std::to_string(errors.size()) + " error(s)") << "\n";
  if (errors.empty()) {
    const TaskMotionReport motions = check_task_motions(task);
    for (const auto& d : motions.diagnostics) errors.push_back(d.to_string());
    out << "  motions: " << describe(motions) << "\n";
  }
  const std::size_t before = errors.size();
  for (const auto& d : check_twin_script(task)) errors.push_back(d.to_string());
  if (std::filesystem::exists(task.dir / "twin.json"))
    out << "  twin.json: " << (errors.size() == before ? "valid" : std::to_string(errors.size() - before) + " error(s)")
        << "\n";
  const StepStateSources sources = step_state_sources(task);
  const auto missing = missing_step_states(sources);
  if (!missing) {
    if (!sources.needed_by.empty()) out << "  step states: from " << join_names(sources.enabled) << "\n";
    return errors;
  }
  // The default run (no --source) may enable a listed step-state monitor (use_default_run).
  HostRunOptions defaults = options;
  std::ostringstream ignored;
  use_default_run(defaults, std::nullopt, ignored);
  const auto with_defaults = load(defaults, ignored);
  if (with_defaults && !missing_step_states(step_state_sources(*with_defaults))) {
    out << "  step states: from " << join_names(step_state_sources(*with_defaults).enabled)
        << " in the default run (no --source) only; with --source, " << *missing << "\n";
  } else {
    errors.push_back(task.files.profile.string() + ": /workflow_config/monitors: " + *missing);
  }
  return errors;
}

}  // namespace

int check_task(const HostRunOptions& options, std::ostream& out, std::ostream& err) {
  auto task = load(options, err);
  if (!task) return 1;
  write_summary(out, *task);
  std::vector<std::string> errors = task_errors(*task, options, out);
  for (const auto& warning : task::shared_write_warnings(*task)) err << "warning: " << warning.to_string() << '\n';
  plugin::DefaultHostServices services("{}", task::to_read_task_json(*task).dump());
  services.set_run(plugin::no_run_json(std::filesystem::absolute(task->dir).lexically_normal().string()).dump());
  plugin::Registry registry(plugin::SearchPath::from_environment(task->dir, options.plugin_paths));
  const plugin::TaskPlugins plugins =
      plugin::instantiate_task_plugins(task->profile.workflow, task->files.profile.string(), registry, services);
  out << "\nplugins: " << plugins.rows.size() << " use(s)\n";
  plugin::write_instance_table(out, plugins.rows);
  errors.insert(errors.end(), plugins.errors.begin(), plugins.errors.end());
  if (!errors.empty()) {
    for (const auto& e : errors) err << "error: " << e << '\n';
    err << "check failed: " << errors.size() << " error(s)\n";
    return 1;
  }
  out << "check passed\n";
  return 0;
}

namespace {

// Why the intent monitor's model endpoint cannot serve this run (nothing listens there),
// or nullopt when it can or when answers come from the model cache instead.
std::optional<std::string> intent_endpoint_down(const task::Task& task, const task::PluginUse& intent,
                                                const HostRunOptions& options) {
  const auto mode = model::parse_cache_mode(options.model_cache_mode);
  if (mode && (*mode == model::CacheMode::replay || *mode == model::CacheMode::replay_or_call)) return std::nullopt;
  if (!task.profile_json.contains("model_endpoints")) return "the profile declares no model_endpoints";
  std::map<std::string, model::EndpointConfig> endpoints;
  try {
    endpoints =
        model::parse_model_endpoints(task.profile_json["model_endpoints"], task.files.profile.string(), "/model_endpoints");
  } catch (const DiagnosticError&) {
    return std::nullopt;  // run_task reports the profile's problems
  }
  const std::string name = intent.config.is_object() ? intent.config.value("endpoint", "default") : "default";
  const auto endpoint = endpoints.find(name);
  if (endpoint == endpoints.end()) return std::nullopt;  // the intent monitor reports it
  const auto failure = model::ChatClient(endpoint->second).probe(0.5);
  if (!failure) return std::nullopt;
  return "nothing answers at model endpoint \"" + name + "\" (" + endpoint->second.base_url + "): " + *failure;
}

}  // namespace

void use_default_run(HostRunOptions& options, std::optional<double> speed, std::ostream& out) {
  options.run.source = "twin";
  options.run.pace_speed = speed.value_or(4.0);
  const bool oracle = options.intent == "oracle" || options.intent == "noisy";
  const bool noisy = options.intent == "noisy";
  bool intent = false, replay = false;
  std::string observed;  // the profile's observed_progress monitor, if any
  std::optional<std::string> intent_down;
  try {
    task::LoadOptions load;
    load.profile = options.profile;
    load.overrides = options.overrides;
    const task::Task task = task::load_task(options.task_dir, load);
    for (const auto& use : task.profile.workflow.monitors) {
      if (use.name == "replay") replay = true;
      if (use.plugin == "observed_progress" && observed.empty()) observed = use.name;
      if (use.name == "intent" && use.enabled) intent = true;
    }
    for (const auto& use : task.profile.workflow.monitors)
      if (use.name == "intent" && use.enabled && (replay || !observed.empty()))
        intent_down = intent_endpoint_down(task, use, options);
  } catch (const DiagnosticError&) {
    return;  // run_task reports the task's problems
  }
  if (intent_down) {
    options.overrides.insert(options.overrides.begin(), "workflow_config.monitors.intent.enabled=false");
    intent = false;
  }
  const bool perception = !intent && !oracle && !observed.empty();
  if (perception) {
    options.overrides.insert(options.overrides.begin(), "workflow_config.monitors." + observed + ".enabled=true");
  } else if (!intent && replay) {
    std::vector<std::string> replay_set = {"workflow_config.monitors.replay.enabled=true",
                                           "workflow_config.monitors.replay.config.from=events"};
    const nlohmann::json noisy_config = noisy ? nlohmann::json::parse(kNoisyReplayConfig) : nlohmann::json::object();
    for (const auto& [key, value] : noisy_config.items())
        replay_set.push_back(fmt::format("workflow_config.monitors.replay.config.{}={}", key, value.dump()));
    options.overrides.insert(options.overrides.begin(), replay_set.begin(), replay_set.end());
  }
  options.intent_source = intent       ? "model"
                          : perception ? "perception"
                          : replay     ? (noisy ? "noisy" : "oracle")
                                       : "none";
  if (intent_down)
    out << "aura-host: the profile's intent monitor needs a model, but " << *intent_down << "; the "
        << (perception ? observed + " monitor (intent from the frames, no model)" : std::string("replay monitor"))
        << " stands in for it in this default run (start the model, or pass --source twin to keep the profile as "
           "written)\n";
  if (!intent && !oracle && observed.empty() && replay)
    out << "aura-host: the profile has no observed_progress monitor, so intent comes from the oracle replay\n";
  out << "aura-host: no --source, so the embedded default runs: the workspace twin (simulated camera and operator), "
      << (intent       ? "intent from the profile's model endpoint"
          : perception ? "intent: perception (the " + observed +
                             " monitor: hands and object locations in the frames, no model, no ground truth; "
                             "--intent oracle for the twin's ground truth)"
          : replay && noisy
              ? std::string("intent: noisy (the replay monitor on the twin's ground truth, delayed, dropped, jittered, "
                            "confidence 0.8: ") + kNoisyReplayConfig + ")"
          : replay     ? std::string("intent: oracle (the replay monitor on the twin's ground truth, no model)")
                       : std::string("no intent monitor"))
      << ", the simulated robot; media time runs at " << options.run.pace_speed << "x real time (--speed)\n";
}

void register_sources() {
  static std::once_flag once;
  std::call_once(once, [] { twin::register_twin_sources(source::process_registry()); });
}

int run_task(const HostRunOptions& options, std::ostream& out, std::ostream& err) {
  register_sources();
  auto loaded = load(options, err);
  if (!loaded) return 2;
  task::Task& task = *loaded;

  std::unique_ptr<model::ModelService> service;
  if (task.profile_json.contains("model_endpoints") && !task.profile_json["model_endpoints"].empty()) {
    std::vector<Diagnostic> diagnostics;
    std::map<std::string, model::EndpointConfig> endpoints;
    try {
      endpoints = model::parse_model_endpoints(task.profile_json["model_endpoints"], task.files.profile.string(),
                                               "/model_endpoints");
    } catch (const DiagnosticError& e) {
      diagnostics = e.diagnostics();
    }
    const auto mode = model::parse_cache_mode(options.model_cache_mode);
    if (!mode) {
      diagnostics.push_back(Diagnostic{"--model-cache-mode", "", 0, 0,
                                       "found \"" + options.model_cache_mode +
                                           "\", expected off, record, replay or replay-or-call"});
    }
    if (!diagnostics.empty()) {
      print_diagnostics(DiagnosticError(diagnostics), err);
      return 2;
    }
    model::ModelServiceOptions service_options;
    service_options.cache_mode = *mode;
    if (options.model_cache) service_options.cache_dir = *options.model_cache;
    try {
      service = std::make_unique<model::ModelService>(std::move(endpoints), service_options);
    } catch (const std::exception& e) {
      err << "error: model service: " << e.what() << "\n";
      return 2;
    }
  }

  print_setup(task, options.run, service != nullptr, out);
  if (!options.intent_source.empty()) out << "  intent:    " << options.intent_source << "\n";
  try {
    plugin::Registry registry(plugin::SearchPath::from_environment(task.dir, options.plugin_paths));
    RunOptions run = options.run;
    run.overrides = options.overrides;
    if (!run.stop) run.stop = &signal_stop();
    if (!options.mode.empty()) run.overrides.push_back("workflow_config.decision_engine.mode=" + options.mode);
    const std::shared_ptr<record::RecorderTap> recorder = start_recording(options, err);
    run.tap = recorder;
    if (options.mqtt_publish) run.tap = std::make_shared<MqttPublisher>(*options.mqtt_publish, recorder);
    Runtime runtime(task, run, registry);
    if (recorder) recorder->set_source(runtime.source_info());
    if (service) {
      runtime.set_model_chat([s = service.get()](const std::string& instance, std::string_view request,
                                                 std::string& response) {
        return plugin::to_aura_status(s->model_chat(instance, request, response));
      });
    }
    install_signal_handlers();
    std::unique_ptr<aura::runtime::RunObserver> observer = options.observer ? options.observer(runtime, task) : nullptr;
    std::unique_ptr<StdinUtterances> typed =
        options.stdin_utterances ? std::make_unique<StdinUtterances>(runtime.control()) : nullptr;
    std::unique_ptr<MqttCommands> commands = options.mqtt_publish && options.mqtt_commands
                                                 ? std::make_unique<MqttCommands>(*options.mqtt_publish, runtime, task)
                                                 : nullptr;
    std::unique_ptr<SpaceMouseBridge> spacemouse;
    if (options.spacemouse) {
      teleop::SpaceMouseConfig config;
      config.socket = *options.spacemouse;
      spacemouse = std::make_unique<SpaceMouseBridge>(config, runtime.control());
    }
    RunResult result = runtime.run();
    spacemouse.reset();
    typed.reset();
    if (commands) commands->run_ended(result);
    commands.reset();
    record_intent_source(result, options, task);
    if (observer) observer->run_ended(result);
    if (service) service->shutdown();
    print_result(result, out);
    score(result, options.run, out);
    if (recorder) report_recording(*recorder, out, err);
    if (options.run.out_dir) out << "outputs in " << options.run.out_dir->string() << "\n";
    out.flush();
    if (observer) observer->before_exit();
    observer.reset();
    if (!result.error.empty()) err << "error: " << result.error << "\n";
    return result.exit_code();
  } catch (const std::exception& e) {
    err << "error: " << e.what() << "\n";
    return 2;
  }
}

}  // namespace aura::host
