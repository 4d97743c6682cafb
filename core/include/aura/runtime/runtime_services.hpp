// aura/runtime/runtime_services.hpp -- the host services plugins get during a run.
//
// Evidence goes to the world model's queue (its single writer folds it at the next
// commit) and to the evidence log; while a monitor's call is being "deferred" (offline
// latency mode) its evidence is held back with a release time instead. read_world serves
// the latest published snapshot, read_task the task as loaded, read_run the run's
// description (task dir, output dir, clock, source), model_chat the model
// service when one is configured (AURA_NOT_SUPPORTED otherwise). Run completions are
// remembered so the dispatcher polls the run at once.
// RATE LIMIT. An instance given limit_evidence_rate() gets a token bucket of `per_s`
// patches a second of host time (media time offline, so offline runs stay deterministic),
// holding one second's worth (at least one); a patch over it is refused with AURA_BUSY before it reaches
// the world model or the log, counted (rate_limited()) and logged once per instance.
// THREAD: every member is safe from any thread.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "aura/plugin/host_services.hpp"
#include "aura/runtime/run_clock.hpp"
#include "aura/world/world_model.hpp"

namespace aura::runtime {

// One submission as logged in evidence.jsonl.
struct EvidenceRecord {
  std::string source;
  double t = 0.0;
  std::uint64_t sequence = 0;  // per source, in submission order
  nlohmann::json patch;
  // What the world model refused of it, found at submission ([] = nothing): each
  // {"pointer", "reason", "message"}, a non-owner's write also "field" and "owners".
  nlohmann::json refused = nlohmann::json::array();
  bool rejected = false;  // refused as a whole (an atomic patch with a refused write)

  // The evidence.jsonl row: t, source, sequence, patch, and refused / rejected when set.
  nlohmann::json to_json() const;
};

// Evidence held back until media time `release_t` (offline latency mode).
struct DeferredEvidence {
  double release_t = 0.0;
  EvidenceRecord record;
};

// The model service behind host->model_chat (HostServices::model_chat's shape): request
// body in, response body out, a status; must not throw.
using ModelChatFn =
    std::function<aura_status(const std::string& instance, std::string_view request, std::string& response)>;

class RuntimeServices final : public plugin::HostServices {
 public:
  // `run_json` is what read_run serves (run_description()).
  RuntimeServices(world::WorldModel& world, const RunClock& clock, std::string task_json,
                  std::string run_json = plugin::no_run_json().dump());

  void log(const std::string& instance, aura_log_level level, std::string_view message) override;
  std::int64_t now_ns() override;
  aura_status emit_evidence(const std::string& instance, nlohmann::json patch) override;
  std::string read_world() override;
  std::string read_task() override;
  aura_status model_chat(const std::string& instance, std::string_view request_json,
                         std::string& response) override;
  void run_finished(const std::string& instance, std::uint64_t run, std::int32_t state,
                    std::string_view message) override;
  std::string read_run() override;

  void set_model_chat(ModelChatFn fn);

  // Evidence of `instance` emitted from now on is held until `release_t` (latency mode);
  // end_deferral() stops that and returns what was held.
  void begin_deferral(const std::string& instance, double release_t);
  std::vector<DeferredEvidence> end_deferral(const std::string& instance);

  // Evidence from the host itself (recorded events, operator commands): logged and queued
  // like a monitor's.
  void submit_from(const std::string& source, double t, nlohmann::json patch);

  // Submits held evidence now (its time becomes the release time).
  void release(DeferredEvidence deferred);

  // What was submitted since the last call, in a deterministic order (time, source,
  // sequence) -- never in thread-arrival order.
  std::vector<EvidenceRecord> take_evidence_log();

  // Instances that reported a finished run since the last call.
  std::set<std::string> take_finished_runs();

  // Caps `instance`'s evidence at `per_s` patches a second (0: no cap). Before the run.
  void limit_evidence_rate(const std::string& instance, double per_s);
  // Patches refused by the rate limit so far, per instance (instances with a limit only).
  std::map<std::string, std::uint64_t> rate_limited() const;

 private:
  void submit(EvidenceRecord record);

  struct RateLimit {
    double per_s = 0.0;
    double tokens = 0.0;
    double last_t = 0.0;
    bool started = false;
    std::uint64_t refused = 0;
    // True when a patch at host time `t` fits; refills at per_s, at most per_s tokens.
    bool take(double t);
  };
  // False (and counted, logged once) when `instance` is over its rate. Under mutex_.
  bool within_rate(const std::string& instance, double t);

  world::WorldModel& world_;
  const RunClock& clock_;
  std::string task_json_;
  const std::string run_json_;

  mutable std::mutex mutex_;
  std::map<std::string, std::uint64_t> sequence_;
  std::map<std::string, double> deferring_;  // instance -> release time
  std::map<std::string, std::vector<DeferredEvidence>> deferred_;
  std::vector<EvidenceRecord> log_;
  std::set<std::string> finished_runs_;
  std::map<std::string, RateLimit> rate_limits_;
  ModelChatFn model_chat_;

  std::mutex snapshot_mutex_;
  // Held, not just its address: a new snapshot allocated where a freed one was would
  // otherwise be taken for it and served stale (runs in one process then differed).
  std::shared_ptr<const void> snapshot_identity_;
  std::string snapshot_text_;
};

}  // namespace aura::runtime
