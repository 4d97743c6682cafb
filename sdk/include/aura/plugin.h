/*
 * aura/plugin.h -- the stable C ABI between the AURA host and its plugins.
 *
 * A plugin is a shared object that exports one symbol, AURA_PLUGIN_ENTRY_NAME. The host
 * calls it with its own ABI version; the plugin answers with a static descriptor (or NULL
 * when it cannot serve that host). Three kinds exist: monitor, skill executor, decision
 * engine. The host offers its services (log, clock, evidence, world model, model chat,
 * the run's description) through aura_host_api.
 *
 * Rules of the contract:
 *  - C99, only <stdint.h> and <stddef.h>. Only C types cross: fixed-width integers,
 *    {ptr,len} string views, opaque handles and function pointers. Structured data crosses
 *    as UTF-8 JSON text.
 *  - Every struct starts with `uint32_t struct_size`. Structs and tables only grow at the
 *    end; a field appended after 1.0 is optional (NULL / absent = not supported). A reader
 *    must check struct_size before touching a field (AURA_HAS_FIELD).
 *  - Major versions must match. A plugin states the minor it *requires* (the lowest whose
 *    additions it uses), apart from the SDK minor it was built with; the host refuses a
 *    plugin whose required minor is newer than its own and reads every field appended
 *    after that minor through struct_size (AURA_HAS_FIELD). A new JSON key (a capability,
 *    a decision field) is not an ABI change and bumps no minor.
 *  - No exception, no allocator and no C++ type ever crosses. Whoever receives a string
 *    copies it before the call returns if it needs it later.
 *  - Calls into one plugin instance are serialized by the host. A plugin may call the host
 *    services from its own threads, but never after its `stop` (monitors) or `destroy`
 *    returned.
 *  - The host never unloads a library while any instance, descriptor or string from it
 *    is alive.
 *
 * Each function and function pointer is marked REQUIRED (the other side must provide it:
 * a host never leaves a host service of its minor NULL, and the host refuses a plugin whose
 * REQUIRED function is NULL) or OPTIONAL (NULL, or beyond struct_size, means "not
 * offered"; check before calling), and documents OWNERSHIP (who owns what is passed and
 * for how long) and THREAD (from which threads it may be called). This header is
 * append-only: never reorder, remove or retype a field; add new ones at the end of a
 * struct and bump the minor.
 */
#ifndef AURA_PLUGIN_H
#define AURA_PLUGIN_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* ---------------------------------------------------------------- versions ---------- */

/* History: 1.0 the first contract; 1.1 appends aura_host_api.read_run; 1.2 appends the
 * monitor capability "typed_input" (a JSON key: a later change would bump no minor);
 * 1.3 appends aura_skill_executor_api.maintain; 1.4 appends aura_host_api.get_string /
 * get_number / get_bool, aura_decision_engine_api.describe, and the descriptor's
 * create_with_error and sdk_abi_minor.
 * A plugin states in its descriptor's abi_minor the lowest minor whose additions it uses,
 * not the SDK's: a plugin built with the 1.4 SDK that uses nothing newer than 1.0 says 0
 * and loads on every 1.x host (plugin.hpp computes it; a C plugin sets it). */
#define AURA_ABI_VERSION_MAJOR 1
#define AURA_ABI_VERSION_MINOR 4

/* The one symbol a plugin exports. */
#define AURA_PLUGIN_ENTRY_NAME "aura_plugin_entry"

#if defined(_WIN32)
#define AURA_PLUGIN_EXPORT __declspec(dllexport)
#else
#define AURA_PLUGIN_EXPORT __attribute__((visibility("default")))
#endif

/* True when `ptr` (a pointer to a struct whose first member is struct_size) is large
 * enough to contain `field`. Use before reading any field appended after 1.0. */
#define AURA_HAS_FIELD(ptr, type, field) \
  ((ptr) != NULL && (ptr)->struct_size >= offsetof(type, field) + sizeof(((type *)0)->field))

/* ---------------------------------------------------------------- basic types ------- */

/* Status codes returned by every fallible function. */
typedef int32_t aura_status;
#define AURA_OK 0
#define AURA_ERROR 1             /* generic failure; details via last_error */
#define AURA_INVALID_ARGUMENT 2  /* the input (JSON, handle, value) was not acceptable */
#define AURA_NOT_SUPPORTED 3     /* the function or service is not available */
#define AURA_NOT_FOUND 4         /* an id (run, skill, key) is unknown */
#define AURA_BUSY 5              /* cannot take this now; try again later */
#define AURA_STOPPED 6           /* the instance is stopped; the call was refused */

/* A borrowed UTF-8 string: `data` need not be NUL-terminated. {NULL, 0} is the empty
 * string. */
typedef struct aura_string_view {
  const char *data;
  size_t size;
} aura_string_view;

/* Receives a string the callee owns. REQUIRED wherever a function takes one: never NULL.
 * OWNERSHIP: `text` is valid only during the callback; copy it to keep it.
 * THREAD: called synchronously, on the caller's thread, before the function that takes
 * the callback returns. */
typedef void (*aura_string_callback)(void *user, aura_string_view text);

/* Plugin kinds. */
typedef int32_t aura_plugin_kind;
#define AURA_KIND_MONITOR 1
#define AURA_KIND_SKILL_EXECUTOR 2
#define AURA_KIND_DECISION_ENGINE 3

/* Log levels, as spdlog's. */
typedef int32_t aura_log_level;
#define AURA_LOG_TRACE 0
#define AURA_LOG_DEBUG 1
#define AURA_LOG_INFO 2
#define AURA_LOG_WARN 3
#define AURA_LOG_ERROR 4

/* States of a skill run (aura_run_status.state, aura_host_api.run_finished). */
typedef int32_t aura_run_state;
#define AURA_RUN_RUNNING 1
#define AURA_RUN_SUCCEEDED 2
#define AURA_RUN_FAILED 3
#define AURA_RUN_CANCELLED 4

/* The documents aura_host_api.get_string / get_number / get_bool read (1.4). A later
 * value is not an ABI change: a host that does not know it answers AURA_NOT_SUPPORTED. */
typedef int32_t aura_document;
#define AURA_DOCUMENT_CONFIG 1
#define AURA_DOCUMENT_TASK 2
#define AURA_DOCUMENT_RUN 3

/* Opaque handles. aura_instance is the plugin's object; the host only passes it back.
 * aura_host_context is the host's per-instance context; the plugin only passes it back. */
typedef struct aura_instance aura_instance;
typedef struct aura_host_context aura_host_context;

/* ---------------------------------------------------------------- host services ----- */

typedef struct aura_host_api {
  uint32_t struct_size;
  uint32_t abi_major;
  uint32_t abi_minor;

  /* REQUIRED. Writes a log line attributed to the instance behind `ctx`. The whole view
   * is logged: a NUL, ESC or DEL byte and invalid UTF-8 appear escaped as \xHH, never
   * cutting the line. OWNERSHIP: `message` is borrowed for the call. THREAD: any thread. */
  void (*log)(aura_host_context *ctx, aura_log_level level, aura_string_view message);

  /* REQUIRED. The host's monotonic clock in nanoseconds: wall-clock based in live runs,
   * media time of the recording in offline runs. Plugins must use it (not their own
   * clock) for anything that ends up in outputs, so offline runs stay deterministic.
   * OWNERSHIP: nothing is passed. THREAD: any thread. */
  int64_t (*now_ns)(aura_host_context *ctx);

  /* REQUIRED. Submits evidence: a JSON patch for the world model, e.g.
   *   {"state": {"resin_added": true}, "objects": {"resin_bottle": {"location": "workplace"}},
   *    "steps": {"add_resin": "completed"}, "events": [...], "confidence": 0.9}
   * The host copies it and applies it later through its single writer; validation errors
   * are logged and counted per source, not returned here.
   * Returns AURA_OK when queued, AURA_STOPPED after the monitor's stop returned,
   * AURA_INVALID_ARGUMENT when `patch_json` is not a JSON object (a view holding a NUL
   * byte included: it is refused whole, never cut at the NUL), AURA_BUSY when the monitor
   * is over its evidence rate (workflow_config "max_evidence_hz"; the patch is dropped and
   * counted in the run's summary.json).
   * OWNERSHIP: borrowed for the call. THREAD: any thread, until stop/destroy returns. */
  aura_status (*emit_evidence)(aura_host_context *ctx, aura_string_view patch_json);

  /* REQUIRED. Passes the current world snapshot (JSON) to `callback`.
   * OWNERSHIP: the text is the host's, valid during the callback only.
   * THREAD: any thread. */
  aura_status (*read_world)(aura_host_context *ctx, aura_string_callback callback, void *user);

  /* REQUIRED. Passes the loaded task (JSON: dag, profile, state_schema, skills, scene) to
   * `callback`. Available from create on. OWNERSHIP and THREAD as read_world. */
  aura_status (*read_task)(aura_host_context *ctx, aura_string_callback callback, void *user);

  /* REQUIRED (the function; the service may be absent). Asks the configured model
   * endpoint for a chat completion. `request_json` is an OpenAI-style chat request body
   * (messages, optional response_format); the host adds the model, key and limits from
   * the task profile, and may answer from its record/replay cache. Blocks until done;
   * the response body (JSON) goes to `callback`.
   * Returns AURA_NOT_SUPPORTED when no model client is configured.
   * OWNERSHIP: request borrowed for the call; response valid during the callback only.
   * THREAD: any thread; may block for the endpoint's timeout. */
  aura_status (*model_chat)(aura_host_context *ctx, aura_string_view request_json,
                            aura_string_callback callback, void *user);

  /* REQUIRED. Reports that a skill run finished (executors); the host also learns it by
   * polling status. `message` is kept whole, with NUL, ESC, DEL and invalid UTF-8 bytes
   * escaped as \xHH. OWNERSHIP: `message` borrowed for the call.
   * THREAD: any thread, until destroy returns. */
  void (*run_finished)(aura_host_context *ctx, uint64_t run, aura_run_state state,
                       aura_string_view message);

  /* ---- added in ABI 1.1: check AURA_HAS_FIELD(host, aura_host_api, read_run) first ---- */

  /* OPTIONAL (1.1; a 1.1 host provides it). Passes what this run is made of (JSON) to
   * `callback`:
   *   {"task_dir": "/abs/tasks/hand_layup",
   *    "output_dir": "/abs/out" | null,            (null: the run writes no outputs)
   *    "clock": "live" | "blocking" | "latency" | null,
   *    "source": {"kind": "episode" | "video" | "camera" | "images" | "pattern" | ...,
   *               "location": "what the user gave",
   *               "annotations": "/abs/.../annotations.json" | null,
   *               "fps": 10.0, "duration_s": 12.0 | null} | null}
   * Paths are absolute. `clock` and `source` are null when the host runs no source
   * (aura-host --check, tools): a plugin must then not fail for want of them. A plugin
   * that writes files of its own (intent.jsonl, overlays) writes them under output_dir,
   * and writes nothing when it is null. Available from create on; the answer does not
   * change during a run. Returns AURA_OK.
   * OWNERSHIP: the text is the host's, valid during the callback only.
   * THREAD: any thread. */
  aura_status (*read_run)(aura_host_context *ctx, aura_string_callback callback, void *user);

  /* ---- added in ABI 1.4: check AURA_HAS_FIELD(host, aura_host_api, get_bool) first ---- */

  /* OPTIONAL (1.4; a 1.4 host provides all three). Typed reads of one value of a JSON
   * document the host holds, so that a plain C plugin needs no JSON parser:
   *   AURA_DOCUMENT_CONFIG  the instance's config as given to create; a member the config
   *                         leaves out reads as the "default" its config_schema states
   *                         for it (found through "properties" along the pointer);
   *   AURA_DOCUMENT_TASK    what read_task passes (e.g. "/task_dir");
   *   AURA_DOCUMENT_RUN     what read_run passes (e.g. "/output_dir", "/source/fps").
   * `json_pointer` is an RFC 6901 pointer, NUL-terminated ("/csv", "/limits/max_bpm";
   * "" is the whole document). get_bool writes 1 or 0.
   * get_string copies the string and a NUL into `buffer` (`capacity` bytes) and writes its
   * length without the NUL to `*length` (when `length` is not NULL); when it does not fit,
   * it writes "" (capacity > 0) and the needed length, and returns AURA_INVALID_ARGUMENT.
   * Returns AURA_OK; AURA_NOT_FOUND when nothing (and no schema default) is there;
   * AURA_INVALID_ARGUMENT when the value has another type or the pointer is malformed;
   * AURA_NOT_SUPPORTED for a document this host does not know. Nothing is logged: the
   * plugin decides what a missing or mistyped value means and says so through last_error.
   * OWNERSHIP: `json_pointer` borrowed for the call; `buffer` and `out` are the caller's,
   * written during the call only. THREAD: any thread, from create on, until destroy. */
  aura_status (*get_string)(aura_host_context *ctx, aura_document document, const char *json_pointer,
                            char *buffer, size_t capacity, size_t *length);
  aura_status (*get_number)(aura_host_context *ctx, aura_document document, const char *json_pointer,
                            double *out);
  aura_status (*get_bool)(aura_host_context *ctx, aura_document document, const char *json_pointer,
                          int32_t *out);
} aura_host_api;

/* ---------------------------------------------------------------- monitor ----------- */

/* Pixel formats of frames. */
typedef int32_t aura_pixel_format;
#define AURA_PIXEL_BGR8 1
#define AURA_PIXEL_RGB8 2
#define AURA_PIXEL_GRAY8 3
#define AURA_PIXEL_BGRA8 4

/* One video frame. OWNERSHIP: the pixels and strings are the host's, borrowed for the
 * duration of on_frame only; copy what you keep. */
typedef struct aura_frame {
  uint32_t struct_size;
  uint32_t width;
  uint32_t height;
  uint32_t stride; /* bytes per row */
  aura_pixel_format pixel_format;
  int64_t timestamp_ns; /* on the host clock (media time offline) */
  uint64_t sequence;    /* frame index within its stream */
  aura_string_view stream; /* "workspace", "wrist", ... */
  const uint8_t *data;
} aura_frame;

typedef struct aura_monitor_api {
  uint32_t struct_size;

  /* REQUIRED. Begins work (threads, devices). THREAD: host thread, serialized per instance. */
  aura_status (*start)(aura_instance *self);

  /* REQUIRED. Ends work. After it returns the plugin must not call emit_evidence any more; the
   * host refuses such calls with AURA_STOPPED. THREAD: serialized per instance. */
  aura_status (*stop)(aura_instance *self);

  /* REQUIRED. Receives a frame. Evidence is emitted through host->emit_evidence, during the call or
   * later from the plugin's own threads. OWNERSHIP: `frame` borrowed for the call.
   * THREAD: a host worker thread, serialized per instance; a slow monitor gets only the
   * newest frame when it is free. */
  aura_status (*on_frame)(aura_instance *self, const aura_frame *frame);

  /* OPTIONAL (NULL = not interested). Receives a host event as JSON: utterances,
   * gestures, robot status, skill completions. OWNERSHIP: borrowed for the call.
   * THREAD: serialized per instance. */
  aura_status (*on_event)(aura_instance *self, aura_string_view event_json);

  /* OPTIONAL (NULL = every frame, fast, no gate). The monitor's scheduling needs as JSON:
   *   {"every_n_frames": 1} or {"every_s": 2.0}, "slow": true|false,
   *   "gate": "activity.active", "streams": ["workspace"],
   *   "typed_input": true (1.2: typed text -- REST, stdin -- goes to this monitor as an
   *   on_event {"type": "typed_utterance", "text", "channel"} instead of a raw utterance
   *   event; the first enabled monitor declaring it gets it),
   *   "recovers": true (a monitor degraded by failures in a row -- on_frame returning
   *   non-OK, e.g. its broker unreachable -- stays due, and its next successful call clears
   *   the degradation; without it a degraded monitor is not called again)
   * The task profile may override each scheduling key. An empty answer ({"", 0}) means
   * the defaults; a failure answers {NULL, 0} with the reason in last_error(self), and the
   * host then refuses the monitor. OWNERSHIP: the plugin's, valid until the next call into
   * the instance. THREAD: serialized per instance. */
  aura_string_view (*capabilities)(aura_instance *self);
} aura_monitor_api;

/* ---------------------------------------------------------------- skill executor ---- */

typedef struct aura_run_status {
  uint32_t struct_size;
  aura_run_state state; /* AURA_RUN_* */
  double progress;   /* 0..1 */
  aura_string_view message; /* OWNERSHIP: the plugin's, valid until the next call */
} aura_run_status;

typedef struct aura_skill_executor_api {
  uint32_t struct_size;

  /* REQUIRED. Which executors and skills this instance serves, as JSON:
   *   {"executors": ["prog"], "skills": ["move_resin_to_workplace", ...]}  ("*" = any).
   * A failure answers {NULL, 0} with the reason in last_error(self).
   * OWNERSHIP: the plugin's, valid until the next call. THREAD: serialized. */
  aura_string_view (*served)(aura_instance *self);

  /* REQUIRED. Starts a skill. `invocation_json` = {"skill": id, "parameters": {...}, "program":
   * path or null, "skill_definition": {...}}, or {"skill": label, "teleop": true} for a
   * teleoperation run (an executor that has none refuses it). Writes a run id (never 0) to `out_run`.
   * AURA_BUSY when it cannot take another run now. OWNERSHIP: borrowed for the call.
   * THREAD: serialized per instance. */
  aura_status (*start)(aura_instance *self, aura_string_view invocation_json, uint64_t *out_run);

  /* REQUIRED. Fills `out` (whose struct_size the host has set) with the run's state.
   * AURA_NOT_FOUND for an unknown run. THREAD: serialized per instance. */
  aura_status (*status)(aura_instance *self, uint64_t run, aura_run_status *out);

  /* REQUIRED. Asks a run to stop; it ends CANCELLED (or FAILED). Safe on a finished run.
   * THREAD: serialized per instance. */
  aura_status (*cancel)(aura_instance *self, uint64_t run);

  /* ---- added in ABI 1.3: check AURA_HAS_FIELD(api, aura_skill_executor_api, maintain) ---- */

  /* OPTIONAL (1.3; NULL = not supported). An operator's maintenance request on the robot behind
   * the executor, as JSON {"action": ...}:
   *   "clear_protective_stop": clear a protective stop, and whatever the robot then needs to
   *       run again (close the safety popup, power on, release the brakes);
   *   "robot_state": only report the robot's state.
   *   "teleop_input" {"run", "twist": [6], "deadman", "gripper"} and "teleop_end" {"run"}: steer
   *       and end a teleoperation run (an invocation with "teleop": true; docs/teleop.md); these
   *       two act on that run while it runs, and AURA_BUSY means it is not running.
   * On AURA_OK the answer (JSON) goes to `callback`:
   *   {"action": ..., "cleared": true|false (false: there was nothing to clear),
   *    "done": ["what was done, with the robot's reply", ...], "safety_mode": "NORMAL",
   *    "robot_mode": "RUNNING", "interrupted_run": id|null (the run a safety stop ended),
   *    "message": "for people"}.
   * Returns AURA_BUSY when the robot refuses for now (a protective stop less than the
   * controller's 5 s old), AURA_ERROR when it cannot be done from here (an emergency stop,
   * the robot unreachable), AURA_NOT_SUPPORTED for an action the executor does not know,
   * AURA_INVALID_ARGUMENT for a request that is not such an object; the reason in
   * last_error. No run may be running (AURA_BUSY otherwise).
   * OWNERSHIP: `request_json` borrowed for the call; the answer is the plugin's, valid
   * during the callback only. THREAD: serialized per instance; it may block while the
   * robot answers (seconds, bounded by the executor's timeouts). */
  aura_status (*maintain)(aura_instance *self, aura_string_view request_json,
                          aura_string_callback callback, void *user);
} aura_skill_executor_api;

/* ---------------------------------------------------------------- decision engine --- */

typedef struct aura_decision_engine_api {
  uint32_t struct_size;

  /* REQUIRED. Decides on a world snapshot (JSON). Writes a decision, a JSON object, to
   * `out_decision`. What the host reads of it:
   *   "type"        REQUIRED, one of "WAIT", "EXECUTE_ACTION", "ASK_HUMAN", "SPEAK",
   *                 "COMPLETE_TASK", "ABORT"; any other answer (not JSON, not an object,
   *                 another type) is logged and taken as WAIT.
   *   "action"      the skill id (string), REQUIRED for EXECUTE_ACTION; else null.
   *   "parameters"  EXECUTE_ACTION: the skill's arguments, an object merged over the
   *                 skill's own parameters for the executor's invocation (absent = {}).
   *   "message"     SPEAK / ASK_HUMAN: the text said or asked (a robot_speech /
   *                 robot_question event); "reason" is read when "message" is absent.
   *   "reason"      ABORT: why; the running skill is cancelled "aborted: <reason>"
   *                 (absent: "aborted: safety"). The world model's safety rules stop the
   *                 robot on their own; an engine's ABORT adds this cancel.
   *   "confidence"  0..1 (absent = 1), and "trace", an array of strings (absent = []),
   *                 both for the decision log.
   *   "target"      not read; null when absent. (hybrid_bt sends the same object as
   *                 "target" and, for EXECUTE_ACTION, as "parameters".)
   * COMPLETE_TASK ends the run as complete; WAIT does nothing. Every other key (e.g.
   * hybrid_bt's "source", "nodes_visited", "timers") is kept as given in the decision log
   * row (decisions.jsonl, with "type" written as "decision") and in the snapshot's last
   * decision, where the engine may read its own state back. The keys "t" and "cycle" are
   * the host's. A new key is not an ABI change.
   * OWNERSHIP: input borrowed for the call; output owned by the plugin, valid until the
   * next call into the instance. THREAD: serialized per instance. */
  aura_status (*decide)(aura_instance *self, aura_string_view world_json,
                        aura_string_view *out_decision);

  /* REQUIRED. Forgets any state kept between decisions. THREAD: serialized per instance. */
  aura_status (*reset)(aura_instance *self);

  /* ---- added in ABI 1.4: check AURA_HAS_FIELD(api, aura_decision_engine_api, describe) ---- */

  /* OPTIONAL (1.4; NULL = the engine does not describe itself). Describes what the engine
   * decides with, for people (aura-host --tree): `format` "text" (indented, one node a
   * line) or "dot" (Graphviz). On AURA_OK the description goes to `callback`; returns
   * AURA_NOT_SUPPORTED for a format it does not offer (a new format is no ABI change).
   * OWNERSHIP: `format` borrowed for the call; the text is the plugin's, valid during the
   * callback only. THREAD: serialized per instance. */
  aura_status (*describe)(aura_instance *self, aura_string_view format, aura_string_callback callback,
                          void *user);
} aura_decision_engine_api;

/* ---------------------------------------------------------------- descriptor -------- */

typedef struct aura_plugin_descriptor {
  uint32_t struct_size;
  uint32_t abi_major; /* the ABI major the plugin was built against; must be the host's */
  uint32_t abi_minor; /* the minor the plugin REQUIRES: the lowest whose additions it uses
                         (not the SDK's; see sdk_abi_minor) */
  aura_plugin_kind kind;

  /* Static, NUL-terminated UTF-8, alive as long as the library is loaded. */
  const char *name;          /* unique plugin name, [a-z0-9_]+ */
  const char *version;       /* the plugin's own version, e.g. "1.2.0" */
  const char *description;   /* one line */
  const char *config_schema; /* JSON Schema of the plugin's config; the host validates */

  /* REQUIRED, unless create_with_error is set (1.4). Creates an instance from its config
   * (JSON, already valid against config_schema). `host` and `ctx` stay valid until
   * destroy returns; the plugin keeps them to call host services. On failure returns
   * non-OK, leaves *out NULL, and the host reads the reason with last_error(NULL) on the
   * same thread (which needs thread-local storage in the plugin; create_with_error does
   * not). A host that has create_with_error calls it instead.
   * OWNERSHIP: config borrowed for the call; *out is the plugin's until destroy.
   * THREAD: a host thread. */
  aura_status (*create)(const aura_host_api *host, aura_host_context *ctx,
                        aura_string_view config_json, aura_instance **out);

  /* REQUIRED. Destroys an instance; afterwards nothing of it may call the host.
   * THREAD: serialized per instance; the last call on it. */
  void (*destroy)(aura_instance *self);

  /* REQUIRED. The reason of the last failed call on `self` (or of the last failed create on
   * this thread when `self` is NULL; a host never passes NULL to a plugin that has
   * create_with_error). OWNERSHIP: the plugin's, valid until the next call into the
   * instance (or the next create on this thread). THREAD: as the failed call. */
  aura_string_view (*last_error)(aura_instance *self);

  /* REQUIRED, exactly one of these, matching `kind`. Static. */
  const aura_monitor_api *monitor;
  const aura_skill_executor_api *skill_executor;
  const aura_decision_engine_api *decision_engine;

  /* ---- added in ABI 1.4: check AURA_HAS_FIELD(d, aura_plugin_descriptor, ...) ---- */

  /* OPTIONAL (1.4). create with an error path that needs no thread-local storage: on
   * failure the plugin passes the reason to `on_error(error_user, reason)` before it
   * returns non-OK (and leaves *out NULL). A 1.4 host calls it instead of create when it
   * is set; a plugin that also wants to load on older hosts sets create as well.
   * OWNERSHIP: config borrowed for the call; the reason is the plugin's, valid during the
   * callback only (the host copies it); *out is the plugin's until destroy.
   * THREAD: a host thread; on_error is called on it, before create_with_error returns. */
  aura_status (*create_with_error)(const aura_host_api *host, aura_host_context *ctx,
                                   aura_string_view config_json, aura_instance **out,
                                   aura_string_callback on_error, void *error_user);

  /* OPTIONAL (1.4; 0 = not said). The AURA_ABI_VERSION_MINOR of the SDK the plugin was
   * built with, apart from the minor it requires (abi_minor); for messages only. */
  uint32_t sdk_abi_minor;
} aura_plugin_descriptor;

/* REQUIRED, exported as AURA_PLUGIN_ENTRY_NAME. The host passes its ABI version; the
 * plugin returns its descriptor, or NULL when it refuses that host (another major).
 * OWNERSHIP: the descriptor is static in the plugin.
 * THREAD: called once per load, on a host thread. */
typedef const aura_plugin_descriptor *(*aura_plugin_entry_fn)(uint32_t host_abi_major,
                                                              uint32_t host_abi_minor);

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* AURA_PLUGIN_H */
