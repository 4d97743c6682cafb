// aura/host/host_run.hpp -- `aura-host --task DIR [run options]`: load the task (with
// its --set overrides), start the model service when the profile declares endpoints, run
// the cycle, and report. Returns the process exit code (0 ok, 1 run error, 2 bad input).
#pragma once

#include <filesystem>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "aura/host/mqtt_publisher.hpp"
#include "aura/runtime/run_observer.hpp"
#include "aura/runtime/run_options.hpp"

namespace aura::host {

struct HostRunOptions {
  std::filesystem::path task_dir;
  std::string profile;                             // --profile NAME (profiles/NAME.json)
  std::vector<std::string> overrides;              // --set key.path=value
  std::vector<std::filesystem::path> plugin_paths;  // --plugin-path
  std::string mode;                                // --mode: the engine mode override
  // --intent: the default run's intent source, "perception" (the observed_progress monitor;
  // what an empty value means), "oracle" (the replay monitor on the twin's step states) or
  // "noisy" (that replay with kNoisyReplayConfig merged into its config).
  std::string intent;
  // What the run takes intent from, as the banner says and summary.json's "intent_source"
  // records: set by use_default_run ("perception", "oracle", "model"); empty: the step-state
  // monitors the profile enables.
  std::string intent_source;
  std::optional<std::filesystem::path> model_cache;  // --model-cache DIR
  std::string model_cache_mode = "off";              // --model-cache-mode
  // --stdin: standard input is read on its own thread, one utterance a line, each submitted
  // as the runtime's Utterance command (source "stdin"), or an operator command ("/recover",
  // "/stop"; operator_commands.hpp); EOF ends the reading, not the run.
  bool stdin_utterances = false;
  // --spacemouse PATH: a SpaceMouse through spacenavd's socket at PATH is the run's
  // teleoperation device (spacemouse_bridge.hpp, docs/teleop.md).
  std::optional<std::string> spacemouse;
  // --record DIR: record the run as an episode folder (docs/recording.md); --record-wrist
  // SPEC: a second camera recorded into its wrist.mp4.
  std::optional<std::filesystem::path> record_dir;
  std::string record_wrist;
  // --mqtt-publish HOST:PORT: the run published under <prefix>/<cell>/ (mqtt_publisher.hpp).
  std::optional<MqttPublishOptions> mqtt_publish;
  // --mqtt-commands (with --mqtt-publish): the REST API's commands on <prefix>/<cell>/api/#
  // (mqtt_commands.hpp).
  bool mqtt_commands = false;
  runtime::RunOptions run;
  runtime::RunObserverFactory observer;  // e.g. the REST API (aura-host --http); none when empty
};

// `--intent noisy`: the replay monitor's config keys merged over "from": "events" (each
// step-state belief 2 s late, +-1 s of seeded jitter, one in five dropped, confidence 0.8;
// no status flips: a flip to completed sticks, docs/intent.md). A study's default "noisy".
inline constexpr const char* kNoisyReplayConfig =
    R"({"delay_s":2,"noise":{"seed":1,"drop":0.2,"jitter_s":1},"confidence":0.8})";

int run_task(const HostRunOptions& options, std::ostream& out, std::ostream& err);

// The composition root's source kinds: registers the areas' schemes above aura/source (the
// twin's "twin") in source::process_registry(), which the Runtime opens its source from.
// Idempotent (the first call registers); run_task calls it.
void register_sources();

// The embedded default run (`aura-host --task DIR` without --source, docs/twin.md): the
// source becomes the workspace twin, paced at `speed` x real time (default 4); unless the
// profile enables the model-driven "intent" monitor, the "replay" monitor is enabled with
// "from": "events" so intent comes from the twin's step_state ground truth (options.intent
// "oracle"), or, by default ("perception"), the profile's observed_progress monitor is
// enabled (model-free intent from the frames; replay when the profile has none). When it does
// but nothing listens at the intent's endpoint (a 0.5 s connect, skipped when answers are
// replayed from the model cache), intent is switched off and replay stands in. Says so on `out`.
void use_default_run(HostRunOptions& options, std::optional<double> speed, std::ostream& out);

// `aura-host --task DIR --check`: loads the task with every cross-file check, prints its
// summary, parses every program with the .prog parser, checks twin.json and that a monitor
// provides the step states the engine waits for (task_check.hpp; passing, with a note, when
// only the default run enables one), then loads and configures every enabled plugin and
// prints the instance table. Exit code 0 only when all of it passed (1 otherwise).
int check_task(const HostRunOptions& options, std::ostream& out, std::ostream& err);

}  // namespace aura::host
