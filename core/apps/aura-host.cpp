// aura-host: runs an AURA task. A thin main: it parses the command line and calls the
// library's commands (aura/host/host_commands.hpp, aura/host/host_run.hpp).
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include <CLI/CLI.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <aura/plugin.h>

#include "aura/action/check.hpp"
#include "aura/api/host_http.hpp"
#include "aura/host/console.hpp"
#include "aura/host/host_commands.hpp"
#include "aura/host/host_run.hpp"
#include "aura/host/task_report.hpp"
#include "aura/plugin/host_services.hpp"
#include "aura/plugin/instance.hpp"
#include "aura/plugin/registry.hpp"
#include "aura/plugin/search_path.hpp"
#include "aura/plugin/task_plugins.hpp"
#include "aura/task/loader.hpp"
#include "aura/twin/episode.hpp"

namespace {

int write_file(const std::string& file, const std::string& text) {
  std::ofstream out(file);
  if (!(out << text)) {
    std::cerr << "error: " << file << ": cannot write\n";
    return 1;
  }
  return 0;
}

std::shared_ptr<const aura::task::Task> load_or_print(const aura::host::HostRunOptions& o) {
  try {
    aura::task::LoadOptions load;
    load.profile = o.profile;
    load.overrides = o.overrides;
    return std::make_shared<const aura::task::Task>(aura::task::load_task(o.task_dir, load));
  } catch (const aura::DiagnosticError& e) {
    for (const auto& d : e.diagnostics()) std::cerr << "error: " << d.to_string() << "\n";
    return nullptr;
  }
}

int dag_export(const aura::host::HostRunOptions& o, const std::string& dot_file, const std::string& png_file) {
  auto task = load_or_print(o);
  if (!task) return 1;
  const std::string dot = aura::task::dag_to_dot(*task);
  if (!dot_file.empty() && write_file(dot_file, dot) != 0) return 1;
  if (png_file.empty()) return 0;
  try {
    aura::host::write_dag_png(*task, png_file);
  } catch (const std::exception& e) {
    std::cerr << "error: --dag-png: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

// --tree: the task's decision engine describes itself (aura_decision_engine_api.describe,
// text then DOT); the host knows no engine's internals.
int print_tree(const aura::host::HostRunOptions& o) {
  auto task = load_or_print(o);
  if (!task) return 1;
  const auto& workflow = task->profile.workflow;
  if (!workflow.decision_engine) {
    std::cerr << "error: " << task->files.profile.string()
              << ": /workflow_config: names no decision_engine, so there is no tree to print\n";
    return 1;
  }
  const aura::task::PluginUse& use = *workflow.decision_engine;
  spdlog::set_default_logger(spdlog::stderr_color_st("aura-host"));  // stdout is the description alone
  nlohmann::json read_task = aura::task::to_read_task_json(*task);
  read_task["overrides"] = o.overrides;  // the engine reloads the task as the host did
  aura::plugin::DefaultHostServices services("{}", read_task.dump());
  services.set_run(aura::plugin::no_run_json(std::filesystem::absolute(task->dir).lexically_normal().string()).dump());
  aura::plugin::Registry registry(aura::plugin::SearchPath::from_environment(task->dir, o.plugin_paths));
  try {
    auto plugin = registry.load(use.plugin);
    const nlohmann::json config = aura::plugin::creation_config(use, *plugin);
    const auto invalid = aura::plugin::validate_config(*plugin, config, task->files.profile.string(), use.pointer);
    for (const auto& d : invalid) std::cerr << "error: " << d.to_string() << "\n";
    if (!invalid.empty()) return 1;
    aura::plugin::DecisionEngineInstance engine(plugin, use.name, config, services);
    const auto text = engine.describe("text");
    if (!text) {
      std::cerr << "error: decision engine \"" << use.name << "\" (plugin \"" << use.plugin
                << "\") does not describe itself (its plugin leaves describe, ABI 1.4, unset), so --tree "
                   "has nothing to print\n";
      return 1;
    }
    std::cout << *text << "\n" << *engine.describe("dot");
    return 0;
  } catch (const aura::plugin::PluginError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
}

int check_program(const aura::host::HostRunOptions& o, const std::string& file) {
  const auto diagnostics = aura::action::check_program(o.task_dir, file);
  for (const auto& d : diagnostics) std::cerr << "error: " << d.to_string() << "\n";
  if (diagnostics.empty()) std::cout << file << ": ok\n";
  return diagnostics.empty() ? 0 : 1;
}

// The command line beyond what HostRunOptions holds directly.
struct Flags {
  aura::host::HostRunOptions o;
  std::string task_dir, source, offline, out_dir, model_cache, dag_dot, dag_png, program, generate;
  std::vector<std::string> plugin_paths;
  bool check = false, list = false, tree = false, live = false;
  std::optional<std::uint64_t> seed;
  std::optional<double> speed;
  std::string log_level = "info";
  std::string http, http_token_env, record;
  std::vector<std::string> http_allow_hosts;
  bool http_linger = false;
  std::string mqtt_publish, mqtt_cell, mqtt_user, mqtt_password_env, mqtt_prefix = "aura";
  std::string mqtt_ca, mqtt_cert, mqtt_key;
  double mqtt_snapshot_every_s = 1.0;
  bool mqtt_commands = false, mqtt_tls = false, mqtt_tls_insecure = false;
};

void add_task_options(CLI::App& app, Flags& f) {
  app.add_option("--task", f.task_dir, "task directory (holding task_profile.json)")->check(CLI::ExistingDirectory);
  app.add_option("--profile", f.o.profile, "use profiles/NAME.json of the task instead of task_profile.json");
  app.add_option("--plugin-path", f.plugin_paths,
                 "extra plugin directory, searched after <task>/plugins and before AURA_PLUGIN_PATH (repeatable)")
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  app.add_flag("--check", f.check, "validate the task and load and configure every plugin it names, then exit");
  app.add_flag("--list-plugins", f.list, "list every plugin on the search path and exit");
  app.add_option("--dag-dot", f.dag_dot, "write the task DAG as Graphviz DOT to FILE and exit");
  app.add_option("--dag-png", f.dag_png, "render the task DAG to FILE (needs Graphviz's dot) and exit");
  app.add_flag("--tree", f.tree, "print the decision engine's compiled behaviour tree (text, then DOT) and exit");
  app.add_option("--check-program", f.program, "parse a .prog FILE against the task's named positions and exit");
  app.add_option("--generate-episode", f.generate,
                 "render an episode of the task with the workspace twin (expert robot) into folder OUT and exit");
  app.add_option("--set", f.o.overrides, "override a profile field, e.g. workflow_config.monitors.perception.enabled=false "
                                         "(repeatable)")
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  app.add_option("--log-level", f.log_level, "trace, debug, info, warn, error or off")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "off"}));
}

void add_run_options(CLI::App& app, Flags& f) {
  app.add_option("--source", f.source, "a video file, an image folder, an episode folder, camera:N or pattern:WxH@FPS");
  app.add_option("--seed", f.seed, "the twin's seed (step durations); default: the task's twin.json");
  app.add_option("--speed", f.speed, "offline runs: play media at X times real time (0: as fast as possible); the "
                                     "default run uses 4")
      ->check(CLI::Range(0.0, 1000.0));
  app.add_option("--offline", f.offline, "run on media time as fast as possible: blocking | latency")
      ->check(CLI::IsMember({"blocking", "latency"}));
  app.add_flag("--live", f.live, "run on the wall clock (the default for cameras)");
  app.add_option("--intent", f.o.intent,
                 "the default run's intent source (no --source): perception (the observed_progress monitor, from "
                 "the frames, no model; the default) | oracle (the replay monitor on the twin's ground truth) | noisy "
                 "(that replay delayed, jittered, with drops and confidence 0.8)")
      ->check(CLI::IsMember({"perception", "oracle", "noisy"}));
  app.add_option("--mode", f.o.mode, "decision engine mode: hybrid | bt-only | llm-only")
      ->check(CLI::IsMember({"hybrid", "bt-only", "llm-only"}));
  app.add_option("--out", f.out_dir, "write decisions.jsonl, evidence.jsonl, snapshots.jsonl, predicted_track.json, "
                                     "summary.json to DIR");
  app.add_option("--max-cycles", f.o.run.max_cycles, "stop after N cycles (0: the profile's loop.max_cycles)");
  app.add_option("--model-cache", f.model_cache, "record/replay cache directory for model calls");
  app.add_option("--model-cache-mode", f.o.model_cache_mode, "off | record | replay | replay-or-call")
      ->check(CLI::IsMember({"off", "record", "replay", "replay-or-call"}));
  app.add_option("--record", f.record, "record the run as an episode folder DIR (videos, signals.h5, events, "
                                       "annotations.json; docs/recording.md)");
  app.add_option("--record-wrist", f.o.record_wrist, "with --record: a second camera (camera:N, ...) into wrist.mp4")
      ->needs("--record");
  app.add_flag("--stdin", f.o.stdin_utterances,
               "read typed utterances from standard input, one a line (as POST /api/utterance; EOF ends reading, "
               "not the run); a line /recover or /stop is an operator command");
  app.add_option("--spacemouse", f.o.spacemouse,
                 "teleoperate with a SpaceMouse through spacenavd's socket PATH (e.g. /var/run/spnav.sock; "
                 "docs/teleop.md); teleoperation itself starts with POST /api/teleop/start or /teleop start");
}

void add_http_options(CLI::App& app, Flags& f) {
  app.add_option("--http", f.http,
                 "serve the REST API and dashboard on HOST:PORT (PORT alone: 127.0.0.1; see docs/api.md)");
  app.add_option("--http-token-env", f.http_token_env,
                 "read the API's bearer token from this environment variable instead of generating one")
      ->needs("--http");
  app.add_option("--http-allow-host", f.http_allow_hosts,
                 "a host name the API also answers to in the Host header, e.g. cell.local (repeatable)")
      ->needs("--http")
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  app.add_flag("--http-linger", f.http_linger, "keep serving the API after the run has ended, until Ctrl-C")
      ->needs("--http");
}

void add_mqtt_options(CLI::App& app, Flags& f) {
  app.add_option("--mqtt-publish", f.mqtt_publish,
                 "publish decisions, status and snapshots on the MQTT broker HOST:PORT (docs/distributed.md)");
  app.add_option("--cell", f.mqtt_cell, "with --mqtt-publish: this cell's name in the topics (default: the task's)")
      ->needs("--mqtt-publish");
  app.add_option("--mqtt-user", f.mqtt_user, "with --mqtt-publish: the broker user")->needs("--mqtt-publish");
  app.add_option("--mqtt-password-env", f.mqtt_password_env,
                 "with --mqtt-publish: read the broker password from this environment variable")
      ->needs("--mqtt-user");
  app.add_option("--mqtt-prefix", f.mqtt_prefix, "with --mqtt-publish: the topic prefix (default aura)")
      ->needs("--mqtt-publish");
  app.add_flag("--mqtt-commands", f.mqtt_commands,
               "with --mqtt-publish: take the REST API's commands as messages on <prefix>/<cell>/api/<path>, "
               "answered on <prefix>/<cell>/api_reply; the broker's ACL says who may send which")
      ->needs("--mqtt-publish");
  app.add_option("--mqtt-snapshot-every", f.mqtt_snapshot_every_s,
                 "with --mqtt-publish: seconds of media time between published snapshots (default 1)")
      ->needs("--mqtt-publish")
      ->check(CLI::PositiveNumber);
  app.add_flag("--mqtt-tls", f.mqtt_tls,
               "with --mqtt-publish: connect over TLS, the broker's certificate checked against the system's CAs "
               "(or --mqtt-ca's)")
      ->needs("--mqtt-publish");
  app.add_option("--mqtt-ca", f.mqtt_ca, "with --mqtt-publish: connect over TLS, trusting the CAs in this PEM FILE")
      ->needs("--mqtt-publish");
  app.add_option("--mqtt-cert", f.mqtt_cert,
                 "with --mqtt-publish: over TLS, present this PEM client certificate FILE (with --mqtt-key)")
      ->needs("--mqtt-publish");
  app.add_option("--mqtt-key", f.mqtt_key, "with --mqtt-cert: the client certificate's unencrypted PEM key FILE")
      ->needs("--mqtt-cert");
  app.add_flag("--mqtt-tls-insecure", f.mqtt_tls_insecure,
               "with --mqtt-publish: over TLS, skip the check that the broker's certificate names HOST")
      ->needs("--mqtt-publish");
}

// The TLS flags into `broker`: false (with the error, naming the flag) when a file is unusable.
bool set_up_mqtt_tls(const Flags& f, aura::mqtt::ClientOptions& broker) {
  if (!f.mqtt_tls && f.mqtt_ca.empty() && f.mqtt_cert.empty() && !f.mqtt_tls_insecure) return true;
  broker.tls = aura::mqtt::Tls{f.mqtt_ca, f.mqtt_cert, f.mqtt_key, f.mqtt_tls_insecure};
  const auto problem = aura::mqtt::check_tls(*broker.tls);
  if (!problem) return true;
  const std::string flag = problem->field == "ca_file" ? "--mqtt-ca" : problem->field == "cert_file" ? "--mqtt-cert"
                                                                                                    : "--mqtt-key";
  std::cerr << "error: " << flag << ": " << problem->message << "\n";
  return false;
}

// --mqtt-publish: false (with the error printed) when the flags are bad.
bool set_up_mqtt(Flags& f) {
  if (f.mqtt_publish.empty()) return true;
  aura::host::MqttPublishOptions m;
  try {
    std::tie(m.broker.host, m.broker.port) = aura::mqtt::parse_broker_address(f.mqtt_publish, "--mqtt-publish");
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return false;
  }
  m.broker.username = f.mqtt_user;
  if (!f.mqtt_password_env.empty()) {
    const char* password = std::getenv(f.mqtt_password_env.c_str());
    if (password == nullptr) {
      std::cerr << "error: --mqtt-password-env: the environment variable " << f.mqtt_password_env << " is not set\n";
      return false;
    }
    m.broker.password = password;
  }
  if (!set_up_mqtt_tls(f, m.broker)) return false;
  m.prefix = f.mqtt_prefix;
  m.cell = f.mqtt_cell.empty() ? std::filesystem::path(f.task_dir).filename().string() : f.mqtt_cell;
  m.snapshot_every_s = f.mqtt_snapshot_every_s;
  f.o.mqtt_publish = m;
  f.o.mqtt_commands = f.mqtt_commands;
  return true;
}

// The run's source, clock and outputs from the flags (the embedded default run without --source).
void set_up_run(Flags& f) {
  aura::host::HostRunOptions& o = f.o;
  if (f.source.empty()) {
    aura::host::use_default_run(o, f.speed, std::cout);
  } else {
    o.run.source = f.source;
    if (f.speed) o.run.pace_speed = *f.speed;
  }
  if (f.seed && o.run.source.rfind("twin", 0) == 0)
    o.run.source += (o.run.source == "twin" ? ":seed=" : ",seed=") + std::to_string(*f.seed);
  const bool camera = f.source.rfind("camera:", 0) == 0;
  if (f.offline == "latency") o.run.clock = aura::runtime::ClockMode::offline_latency;
  else if (f.live || (camera && f.offline.empty())) o.run.clock = aura::runtime::ClockMode::live;
  else o.run.clock = aura::runtime::ClockMode::offline_blocking;
  if (!f.out_dir.empty()) o.run.out_dir = std::filesystem::path(f.out_dir);
  o.run.console = aura::host::console_writers();
  if (!f.record.empty()) o.record_dir = std::filesystem::path(f.record);
  if (!f.model_cache.empty()) o.model_cache = std::filesystem::path(f.model_cache);
}

// --http: the REST API beside the run. False (with the error printed) when the flags are bad.
bool set_up_http(Flags& f) {
  if (f.http.empty()) return true;
  aura::api::HttpOptions options;
  try {
    std::tie(options.server.address, options.server.port) = aura::api::parse_listen_address(f.http);
    if (!f.http_token_env.empty()) aura::api::resolve_token(f.http_token_env);  // fail before anything starts
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return false;
  }
  options.token_env = f.http_token_env;
  options.linger = f.http_linger;
  options.stop = &aura::host::signal_stop();
  options.server.allowed_hosts = f.http_allow_hosts;
  f.o.observer = aura::api::http_observer(std::move(options), std::cout);
  return true;
}

// What the flags ask for once parsed: one of the commands that exit, or the run.
int dispatch(Flags& f, const CLI::App& app) {
  aura::host::HostRunOptions& o = f.o;
  spdlog::set_level(spdlog::level::from_str(f.log_level));
  for (const auto& p : f.plugin_paths) o.plugin_paths.emplace_back(p);
  aura::host::HostOptions host;
  host.plugin_paths = o.plugin_paths;
  if (f.list) return aura::host::list_plugins(host, std::cout, std::cerr);
  if (f.task_dir.empty()) {
    std::cerr << "aura-host: nothing to do; give --task DIR (with --check to only check it) or --list-plugins\n"
              << app.help();
    return 2;
  }
  o.task_dir = f.task_dir;
  if (!f.dag_dot.empty() || !f.dag_png.empty()) return dag_export(o, f.dag_dot, f.dag_png);
  if (f.tree) return print_tree(o);
  if (!f.program.empty()) return check_program(o, f.program);
  if (f.check) return aura::host::check_task(o, std::cout, std::cerr);
  if (!f.generate.empty())
    return aura::twin::generate_episode_command(o.task_dir, o.overrides, o.profile, f.generate, f.seed,
                                                f.source.rfind("twin", 0) == 0 ? f.source : "", std::cout, std::cerr);
  if (!f.source.empty() && !o.intent.empty()) {
    std::cerr << "error: --intent: applies to the embedded default run (no --source); with --source the profile's "
                 "monitors (and --set) choose the intent source\n";
    return 2;
  }
  set_up_run(f);
  if (!set_up_http(f) || !set_up_mqtt(f)) return 2;
  return aura::host::run_task(o, std::cout, std::cerr);
}

}  // namespace

int main(int argc, char** argv) {
  // A closed stdout (`aura-host ... | head`) must not kill the run before its outputs are
  // written: console writes then fail quietly (EPIPE).
  std::signal(SIGPIPE, SIG_IGN);
  CLI::App app{"aura-host: watches a person carry out a task and lets a robot assist, with plugins for "
               "perception (monitors), decisions (decision engine) and robot skills (skill executors)."};
  app.set_version_flag("--version", std::string("aura-host ") + aura::host::host_version() + " (plugin ABI " +
                                        std::to_string(AURA_ABI_VERSION_MAJOR) + "." +
                                        std::to_string(AURA_ABI_VERSION_MINOR) + ")");
  Flags flags;
  add_task_options(app, flags);
  add_run_options(app, flags);
  add_http_options(app, flags);
  add_mqtt_options(app, flags);
  CLI11_PARSE(app, argc, argv);
  return dispatch(flags, app);
}
