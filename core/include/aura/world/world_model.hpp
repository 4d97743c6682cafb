// aura/world/world_model.hpp -- the shared world model (paper §3.4, DESIGN §6).
//
// Four parts: the task's fields (FieldTable), the Semantic Scene Graph (state variables,
// objects, agents, regions, relations, DAG step status), per-cycle sensing (rolling frame
// buffer, latest result per evidence source) and workflow control (last decision,
// append-only decision history, digest of the last decided state, cycle counter,
// completion and error flags).
//
// THREADS. One writer. submit() may be called from any thread: it checks the patch at once
// (parse_patch, on the caller's thread) and queues it. Everything else that changes the
// model -- commit_cycle(), apply(), push_frame(), record_decision(), mark_decided(),
// set_error(), set_complete() -- and the direct readers (value(), digest(), ...) belong to
// the writer thread. Other threads read published snapshots: snapshot(), history(),
// source_stats() are safe from any thread.
//
// CONFLICTS. commit_cycle() folds the queued evidence in a fixed order: ascending
// (source priority, evidence time, source name, per-source sequence). A field written
// twice in one cycle therefore ends with the write of the highest-priority source, and
// among equal priorities the latest time (then the greater source name, then the later
// sequence) -- never with whichever thread came last. Per-source sequence numbers are
// assigned in submit order, so one source must submit from one thread at a time (or set
// Evidence::sequence itself).
//
// REDUCERS. state/objects/agents: latest write. steps: advance only (pending <
// in_progress < completed) unless the source is in WorldOptions::step_authorities.
// events: append. relations: set add/remove. extensions: key-wise merge (RFC 7386).
//
// ATOMICITY. A patch with any refused write changes nothing, unless it is partial
// (Evidence::partial or "partial": true), in which case its valid writes apply. Every
// refusal is logged (spdlog, warn) and counted per source and reason.
//
// OWNERS. A field with owners (WorldSpec::field_owners) takes writes only from them and
// from WorldOptions::owner_exempt. Another source's write to it is dropped alone
// (not_owner) and the rest of its patch applies, partial or not (status "partial").
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "aura/world/evidence.hpp"
#include "aura/world/field_table.hpp"
#include "aura/world/frame_buffer.hpp"
#include "aura/world/snapshot.hpp"
#include "aura/world/value.hpp"
#include "aura/world/world_spec.hpp"

namespace aura::world {

struct SourceStats {
  std::uint64_t submitted = 0;         // patches received
  std::uint64_t applied = 0;           // applied whole
  std::uint64_t partially_applied = 0;  // partial patches applied with some writes refused
  std::uint64_t rejected = 0;          // patches refused as a whole
  std::uint64_t refused_writes = 0;    // individual refusals (sum of by_reason)
  std::uint64_t stale_writes = 0;      // step writes ignored because they went backwards
  std::array<std::uint64_t, kRejectReasonCount> by_reason{};
  std::string last_rejection;          // "/state/resin_added: type_mismatch: found ..."
};

// The latest evidence of a source (monitor or bridge), as of its last application.
struct SourceResult {
  double t = 0.0;
  double confidence = 1.0;
  std::uint64_t cycle = 0;   // the cycle that applied it
  std::string status;        // "applied" | "partial" | "rejected"
  nlohmann::json patch;      // the evidence as submitted
};

struct CycleReport {
  std::uint64_t cycle = 0;
  std::size_t evidence = 0;  // patches folded this cycle
  std::size_t applied = 0;   // applied whole or in part
  std::size_t rejected = 0;  // refused whole
  std::uint64_t digest = 0;
  bool digest_changed = false;  // against the previous cycle
};

// The write that last changed a field: which source, the evidence's time, when the host
// received it (steady clock ns) and in which cycle it was received and applied. A write of
// the value a field already has changes nothing here. source is empty before any write.
struct Provenance {
  std::string source;
  double t = 0.0;
  std::int64_t received_ns = 0;
  std::uint64_t received_cycle = 0;
  std::uint64_t applied_cycle = 0;
};

// What submit() found. Every refusal of a patch is decided by the patch, its source and the
// task, never by the model's state, so this is what the fold will do with it.
struct SubmitResult {
  bool refused_whole = false;            // an atomic patch with a refused write
  std::vector<Rejection> rejections;     // the patch's own refusals
  std::vector<OwnerRefusal> not_owned;   // writes dropped: the source does not own the field
  bool ok() const { return rejections.empty() && not_owned.empty(); }
};

// Outcome of applying one patch.
struct ApplyResult {
  bool applied = false;  // something (or everything) was applied
  std::size_t writes = 0;
  std::size_t stale = 0;
  std::vector<Rejection> rejections;
};

class WorldModel {
 public:
  // Throws std::invalid_argument when the spec is inconsistent.
  explicit WorldModel(WorldSpec spec);

  WorldModel(const WorldModel&) = delete;
  WorldModel& operator=(const WorldModel&) = delete;

  // ---- any thread ------------------------------------------------------------------------
  SubmitResult submit(Evidence evidence);
  // Parses `patch_json`; false (and a malformed refusal counted for `source`) when it is
  // not a JSON object -- what host->emit_evidence answers AURA_INVALID_ARGUMENT to.
  bool submit_text(std::string source, double t, std::string_view patch_json);
  std::shared_ptr<const Snapshot> snapshot() const;  // the latest published snapshot
  const SnapshotHistory& history() const { return history_; }
  std::map<std::string, SourceStats> source_stats() const;
  std::size_t queued() const;
  // The queued patches per source: what the next commit would fold (at the end of a run,
  // what was emitted after the last commit).
  std::map<std::string, std::size_t> queued_by_source() const;
  const FieldTable& fields() const { return fields_; }  // immutable
  const WorldSpec& spec() const { return spec_; }       // immutable

  // ---- writer thread ---------------------------------------------------------------------
  // Folds every queued patch (see CONFLICTS), advances the cycle counter to `cycle` and
  // the clock to `t`, recomputes the digest and publishes a snapshot.
  CycleReport commit_cycle(std::uint64_t cycle, double t);
  // Applies one patch at once, outside the queue (the runtime's own writes, e.g. marking
  // the robot busy at dispatch). Does not publish; the next commit or publish() does.
  ApplyResult apply(const Evidence& evidence);
  // A skill's effects as one atomic evidence patch from `source` (e.g. "skill:<id>").
  // Throws std::invalid_argument naming the first path that is no field.
  Evidence effects_evidence(std::string source, double t,
                            const std::vector<std::pair<std::string, nlohmann::json>>& assignments) const;

  void push_frame(Frame frame);
  // Appends to the decision history, makes it the last decision, remembers the current
  // digest as the last decided state, and republishes.
  void record_decision(nlohmann::json decision);
  // Remembers the current digest as the last decided state without recording a decision
  // (the engine ran and had nothing to do); shows in the next published snapshot.
  void mark_decided();
  // True when the digest differs from the last decided state (always before the first).
  bool changed_since_decision() const;
  void set_error(std::string message);  // republishes
  void set_complete();                  // republishes
  void publish();                        // publishes a snapshot of the state now (rendered lazily)

  std::uint64_t cycle() const { return cycle_; }
  double time() const { return t_; }
  bool complete() const { return complete_; }
  const std::string& error() const { return error_; }
  // The change digest: FNV-1a 64 over, in this order, the tag "aura-digest-v1"; for each
  // object in sorted id order, "L", its id and its location; "R" and the robot status (if
  // there is a robot); for each step in sorted id order that is completed, "S" and its
  // id; "P" and the phase variable's value (if the schema has it); then for each of
  // WorldOptions::watched_fields not already covered, in sorted path order, "W", its path
  // and its value. Every string is followed by a 0 byte; values are written as
  // Value::to_string().
  std::uint64_t digest() const { return digest_; }
  std::optional<std::uint64_t> last_decided_digest() const { return last_decided_digest_; }

  const Value& value(FieldId id) const { return values_[id]; }
  std::optional<Value> value(std::string_view path) const;
  // The write that last changed field `id` (see Provenance).
  const Provenance& provenance(FieldId id) const { return provenance_[id]; }
  // The watched fields (WorldOptions::watched_fields) and the default digest inputs, as ids.
  const std::vector<FieldId>& digest_fields() const { return digest_fields_; }
  const std::set<RelationSpec>& relations() const { return relations_; }
  const nlohmann::json& extensions() const { return *extensions_; }
  const std::map<std::string, std::shared_ptr<const SourceResult>>& source_results() const { return results_; }
  const FrameBuffer& frames() const { return frames_; }
  const std::deque<nlohmann::json>& decision_history() const { return decisions_; }
  std::uint64_t decisions_recorded() const { return decisions_recorded_; }
  const std::deque<nlohmann::json>& event_log() const { return event_log_; }
  const std::vector<nlohmann::json>& cycle_events() const { return cycle_events_; }

  // The snapshot JSON of the current state (what a published snapshot renders). See
  // docs/world-model.md.
  nlohmann::json to_json() const;
  std::uint64_t compute_digest() const;

 private:
  struct Pending {
    Evidence evidence;
    ParsedPatch parsed;
    int priority = 0;
  };

  bool owner_exempt(const std::string& source) const;

  struct Layout;         // what never changes: the spec and its field table
  struct SnapshotState;  // a copy of what changes, taken at publish() and rendered later

  Pending prepare(Evidence evidence) const;
  void resolve_digest_fields();  // constructor: watched_fields_ and digest_fields_
  std::shared_ptr<const SnapshotState> capture() const;
  static nlohmann::json render(const SnapshotState& state);
  ApplyResult apply_pending(Pending&& pending);  // moves the patch into results_
  void count(const std::string& source, const ApplyResult& result);
  void check_completion();

  std::shared_ptr<const Layout> layout_;
  const WorldSpec& spec_;
  const FieldTable& fields_;

  // Queue (any thread).
  mutable std::mutex queue_mutex_;
  std::vector<Pending> queue_;
  std::map<std::string, std::uint64_t> next_sequence_;

  mutable std::mutex stats_mutex_;
  std::map<std::string, SourceStats> stats_;

  // Model state (writer thread).
  std::vector<Value> values_;
  std::vector<Provenance> provenance_;  // parallel to values_
  std::set<RelationSpec> relations_;
  // Shared with published snapshots; replaced (copy on write), never modified in place.
  std::shared_ptr<const nlohmann::json> extensions_ = std::make_shared<const nlohmann::json>(nlohmann::json::object());
  std::map<std::string, std::shared_ptr<const SourceResult>> results_;
  std::vector<nlohmann::json> cycle_events_;
  std::deque<nlohmann::json> event_log_;
  FrameBuffer frames_;
  std::deque<nlohmann::json> decisions_;
  std::uint64_t decisions_recorded_ = 0;
  std::shared_ptr<const nlohmann::json> last_decision_ = std::make_shared<const nlohmann::json>(nlohmann::json::object());
  std::uint64_t cycle_ = 0;
  std::atomic<std::uint64_t> receiving_cycle_{1};  // the cycle submit() stamps (cycle_ + 1)
  double t_ = 0.0;
  bool complete_ = false;
  std::string error_;
  std::uint64_t digest_ = 0;
  std::optional<std::uint64_t> last_decided_digest_;

  // Digest inputs, precomputed in sorted order.
  std::vector<FieldId> location_fields_;
  std::optional<FieldId> robot_status_field_;
  std::vector<FieldId> step_fields_;
  std::optional<FieldId> phase_field_;
  std::vector<FieldId> watched_fields_;  // hashed as "W" (those not covered above)
  std::vector<FieldId> digest_fields_;   // everything the digest reads
  std::vector<FieldId> terminal_fields_;

  mutable std::mutex publish_mutex_;
  std::shared_ptr<const Snapshot> published_;
  SnapshotHistory history_;
};

}  // namespace aura::world
