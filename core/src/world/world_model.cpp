// WorldModel: the single-writer fold of evidence into the scene graph, the digest and the
// snapshots.
#include "aura/world/world_model.hpp"

#include <algorithm>
#include <chrono>
#include <stdexcept>
#include <tuple>

#include <spdlog/spdlog.h>

#include "aura/world/digest.hpp"

namespace aura::world {

namespace {

std::int64_t steady_now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

int step_rank(const Value& value) {
  if (value.kind() != Value::Kind::string) return -1;  // unknown
  const auto& statuses = step_statuses();
  auto it = std::find(statuses.begin(), statuses.end(), value.as_string());
  return it == statuses.end() ? -1 : static_cast<int>(it - statuses.begin());
}

nlohmann::json relation_json(const RelationSpec& relation) {
  return {{"subject", relation.subject}, {"relation", relation.relation}, {"object", relation.object}};
}

}  // namespace

struct WorldModel::Layout {
  explicit Layout(WorldSpec s) : spec(std::move(s)), fields(spec) {}
  WorldSpec spec;
  FieldTable fields;
};

struct WorldModel::SnapshotState {
  struct FrameMeta {
    std::uint64_t index;
    double t;
    int width;
    int height;
    std::string source;
  };
  std::shared_ptr<const Layout> layout;
  std::uint64_t cycle = 0;
  double t = 0.0;
  std::vector<Value> values;
  std::set<RelationSpec> relations;
  std::shared_ptr<const nlohmann::json> extensions;
  std::map<std::string, SourceStats> stats;
  std::map<std::string, std::shared_ptr<const SourceResult>> results;
  std::vector<FrameMeta> frames;
  std::vector<nlohmann::json> cycle_events;
  std::shared_ptr<const nlohmann::json> last_decision;
  std::uint64_t decisions_recorded = 0;
  bool complete = false;
  std::string error;
  std::uint64_t digest = 0;
  std::optional<std::uint64_t> last_decided_digest;
};

WorldModel::WorldModel(WorldSpec spec)
    : layout_(std::make_shared<const Layout>(std::move(spec))),
      spec_(layout_->spec),
      fields_(layout_->fields),
      frames_(std::max<std::size_t>(spec_.options.frame_buffer_size, 1)),
      history_(std::max<std::size_t>(spec_.options.history_size, 1)) {
  values_.reserve(fields_.size());
  for (const auto& field : fields_.fields()) values_.push_back(field.initial);
  provenance_.resize(values_.size());
  for (const auto& relation : spec_.relations) {
    if (!fields_.is_entity(relation.subject) || !fields_.is_entity(relation.object)) {
      throw std::invalid_argument("world model: relation " + relation.subject + " " + relation.relation + " " +
                                  relation.object + " names an entity the scene does not have");
    }
    if (!is_known_relation(relation.relation)) {
      throw std::invalid_argument("world model: unknown relation \"" + relation.relation + "\"");
    }
    relations_.insert(relation);
  }

  // Digest inputs: fields are sorted by path, so objects' "<id>.location" come in a fixed
  // order; steps likewise.
  for (FieldId id = 0; id < fields_.size(); ++id) {
    const Field& field = fields_[id];
    if (field.section == Section::object && field.key == "location") location_fields_.push_back(id);
    if (field.section == Section::step) step_fields_.push_back(id);
  }
  if (!fields_.robot_id().empty()) robot_status_field_ = fields_.find(Section::agent, fields_.robot_id(), "status");
  phase_field_ = fields_.find(Section::state, "", spec_.options.phase_variable);
  resolve_digest_fields();
  for (const auto& terminal : spec_.terminal_steps) {
    auto id = fields_.find(Section::step, terminal, "status");
    if (!id) throw std::invalid_argument("world model: terminal step " + terminal + " is not a step");
    terminal_fields_.push_back(*id);
  }
  digest_ = compute_digest();
  publish();
}

void WorldModel::resolve_digest_fields() {
  std::set<FieldId> covered(location_fields_.begin(), location_fields_.end());
  covered.insert(step_fields_.begin(), step_fields_.end());
  if (robot_status_field_) covered.insert(*robot_status_field_);
  if (phase_field_) covered.insert(*phase_field_);
  std::vector<std::string> paths = spec_.options.watched_fields;
  std::sort(paths.begin(), paths.end());
  paths.erase(std::unique(paths.begin(), paths.end()), paths.end());
  for (const auto& path : paths) {
    auto id = fields_.find(path);
    if (!id) throw std::invalid_argument("world model: watched field \"" + path + "\" is not a field");
    if (covered.insert(*id).second) watched_fields_.push_back(*id);
  }
  digest_fields_.assign(covered.begin(), covered.end());
}

// ---- any thread ----------------------------------------------------------------------------

WorldModel::Pending WorldModel::prepare(Evidence evidence) const {
  Pending pending;
  pending.parsed = parse_patch(fields_, evidence.patch);
  if (pending.parsed.t) evidence.t = *pending.parsed.t;
  if (pending.parsed.confidence) evidence.confidence = *pending.parsed.confidence;
  if (pending.parsed.partial) evidence.partial = *pending.parsed.partial;
  if (fields_.has_owners() && !owner_exempt(evidence.source)) {
    drop_unowned_writes(fields_, evidence.source, pending.parsed);
  }
  auto priority = spec_.source_priority.find(evidence.source);
  pending.priority = priority == spec_.source_priority.end() ? 0 : priority->second;
  pending.evidence = std::move(evidence);
  return pending;
}

bool WorldModel::owner_exempt(const std::string& source) const {
  for (const auto& exempt : spec_.options.owner_exempt) {
    const bool prefix = !exempt.empty() && exempt.back() == ':';
    if (prefix ? source.rfind(exempt, 0) == 0 : source == exempt) return true;
  }
  return false;
}

SubmitResult WorldModel::submit(Evidence evidence) {
  if (evidence.received_ns == 0) evidence.received_ns = steady_now_ns();
  if (evidence.received_cycle == 0) evidence.received_cycle = receiving_cycle_.load();
  Pending pending = prepare(std::move(evidence));  // parsing happens on the caller's thread
  SubmitResult result;
  if (!pending.parsed.ok() || !pending.parsed.not_owned.empty()) {
    result.refused_whole = !pending.parsed.ok() && !pending.evidence.partial;
    result.rejections = pending.parsed.rejections;
    result.not_owned = pending.parsed.not_owned;
  }
  {
    std::lock_guard lock(stats_mutex_);
    ++stats_[pending.evidence.source].submitted;
  }
  std::lock_guard lock(queue_mutex_);
  auto& next = next_sequence_[pending.evidence.source];
  if (pending.evidence.sequence == 0) pending.evidence.sequence = ++next;
  else next = std::max(next, pending.evidence.sequence);
  queue_.push_back(std::move(pending));
  return result;
}

bool WorldModel::submit_text(std::string source, double t, std::string_view patch_json) {
  nlohmann::json patch = nlohmann::json::parse(patch_json, nullptr, /*allow_exceptions=*/false);
  if (patch.is_discarded() || !patch.is_object()) {
    std::string message = patch.is_discarded() ? "the evidence is not valid JSON"
                                               : std::string("found ") + patch.type_name() + ", expected a JSON object";
    spdlog::warn("world: evidence from '{}' refused: {}", source, message);
    std::lock_guard lock(stats_mutex_);
    auto& stats = stats_[source];
    ++stats.submitted;
    ++stats.rejected;
    ++stats.refused_writes;
    ++stats.by_reason[static_cast<std::size_t>(RejectReason::malformed)];
    stats.last_rejection = "/: malformed: " + message;
    return false;
  }
  Evidence evidence;
  evidence.source = std::move(source);
  evidence.t = t;
  evidence.patch = std::move(patch);
  submit(std::move(evidence));
  return true;
}

std::shared_ptr<const Snapshot> WorldModel::snapshot() const {
  std::lock_guard lock(publish_mutex_);
  return published_;
}

std::map<std::string, SourceStats> WorldModel::source_stats() const {
  std::lock_guard lock(stats_mutex_);
  return stats_;
}

std::size_t WorldModel::queued() const {
  std::lock_guard lock(queue_mutex_);
  return queue_.size();
}

std::map<std::string, std::size_t> WorldModel::queued_by_source() const {
  std::lock_guard lock(queue_mutex_);
  std::map<std::string, std::size_t> out;
  for (const auto& pending : queue_) ++out[pending.evidence.source];
  return out;
}

// ---- writer thread -------------------------------------------------------------------------

ApplyResult WorldModel::apply_pending(Pending&& pending) {
  const Evidence& evidence = pending.evidence;
  const ParsedPatch& parsed = pending.parsed;
  const std::string& source = evidence.source;
  ApplyResult result;
  result.rejections = parsed.rejections;
  for (const auto& refusal : parsed.not_owned) result.rejections.push_back(refusal.rejection);
  const bool atomic_refusal = !parsed.ok() && !evidence.partial;

  if (!atomic_refusal) {
    const bool authority = spec_.options.step_authorities.contains(evidence.source);
    for (const auto& write : parsed.writes) {
      Value& current = values_[write.field];
      if (fields_[write.field].reducer == Reducer::advance && !authority &&
          step_rank(write.value) < step_rank(current)) {
        ++result.stale;
        continue;
      }
      if (!(current == write.value)) {
        provenance_[write.field] = {evidence.source, evidence.t, evidence.received_ns, evidence.received_cycle, cycle_};
      }
      current = write.value;
      ++result.writes;
    }
    for (std::size_t i = 0; i < parsed.events.size(); ++i) {
      nlohmann::json event = parsed.events[i];
      event["source"] = evidence.source;
      event["t"] = evidence.t;
      event["cycle"] = cycle_;
      cycle_events_.push_back(std::move(event));
    }
    for (const auto& relation : parsed.relations_removed) relations_.erase(relation);
    for (const auto& relation : parsed.relations_added) relations_.insert(relation);
    if (!parsed.extensions.empty()) {
      auto extensions = std::make_shared<nlohmann::json>(*extensions_);
      for (const auto& [name, patch] : parsed.extensions) {
        nlohmann::json& target = (*extensions)[name];
        if (!target.is_object()) target = nlohmann::json::object();
        target.merge_patch(patch);
        if (target.empty()) extensions->erase(name);
      }
      extensions_ = std::move(extensions);
    }
    result.applied = true;
  }

  auto latest = std::make_shared<SourceResult>();
  latest->t = evidence.t;
  latest->confidence = evidence.confidence;
  latest->cycle = cycle_;
  latest->status = atomic_refusal ? "rejected" : (result.rejections.empty() ? "applied" : "partial");
  latest->patch = std::move(pending.evidence.patch);
  results_[source] = std::move(latest);

  count(source, result);
  check_completion();
  return result;
}

void WorldModel::count(const std::string& source, const ApplyResult& result) {
  for (const auto& rejection : result.rejections) {
    spdlog::warn("world: evidence from '{}'{}: {}", source, result.applied ? " (write dropped)" : " refused",
                 rejection.to_string());
  }
  std::lock_guard lock(stats_mutex_);
  SourceStats& stats = stats_[source];
  if (!result.applied) ++stats.rejected;
  else if (result.rejections.empty()) ++stats.applied;
  else ++stats.partially_applied;
  stats.stale_writes += result.stale;
  stats.refused_writes += result.rejections.size();
  for (const auto& rejection : result.rejections) ++stats.by_reason[static_cast<std::size_t>(rejection.reason)];
  if (!result.rejections.empty()) stats.last_rejection = result.rejections.front().to_string();
}

void WorldModel::check_completion() {
  if (complete_) return;
  for (FieldId id : terminal_fields_) {
    if (step_rank(values_[id]) == 2) {
      complete_ = true;
      return;
    }
  }
}

ApplyResult WorldModel::apply(const Evidence& evidence) {
  {
    std::lock_guard lock(stats_mutex_);
    ++stats_[evidence.source].submitted;
  }
  Evidence stamped = evidence;
  if (stamped.received_ns == 0) stamped.received_ns = steady_now_ns();
  if (stamped.received_cycle == 0) stamped.received_cycle = cycle_;
  ApplyResult result = apply_pending(prepare(std::move(stamped)));
  digest_ = compute_digest();
  return result;
}

Evidence WorldModel::effects_evidence(std::string source, double t,
                                      const std::vector<std::pair<std::string, nlohmann::json>>& assignments) const {
  std::vector<std::string> unknown;
  Evidence evidence;
  evidence.source = std::move(source);
  evidence.t = t;
  evidence.patch = patch_from_assignments(fields_, assignments, &unknown);
  if (!unknown.empty()) throw std::invalid_argument("world model: effect on unknown field " + unknown.front());
  return evidence;
}

CycleReport WorldModel::commit_cycle(std::uint64_t cycle, double t) {
  std::vector<Pending> batch;
  {
    std::lock_guard lock(queue_mutex_);
    batch.swap(queue_);
  }
  std::sort(batch.begin(), batch.end(), [](const Pending& a, const Pending& b) {
    return std::tie(a.priority, a.evidence.t, a.evidence.source, a.evidence.sequence) <
           std::tie(b.priority, b.evidence.t, b.evidence.source, b.evidence.sequence);
  });

  const std::uint64_t previous_digest = digest_;
  cycle_ = cycle;
  receiving_cycle_.store(cycle + 1);
  t_ = t;
  cycle_events_.clear();

  CycleReport report;
  report.cycle = cycle;
  report.evidence = batch.size();
  for (auto& pending : batch) {
    ApplyResult result = apply_pending(std::move(pending));
    if (result.applied) ++report.applied;
    else ++report.rejected;
  }
  // Events of the cycle read in time order, whatever the priorities of their sources.
  std::stable_sort(cycle_events_.begin(), cycle_events_.end(), [](const nlohmann::json& a, const nlohmann::json& b) {
    return a["t"].get<double>() < b["t"].get<double>();
  });
  for (const auto& event : cycle_events_) event_log_.push_back(event);
  while (event_log_.size() > spec_.options.event_log_limit) event_log_.pop_front();

  digest_ = compute_digest();
  report.digest = digest_;
  report.digest_changed = digest_ != previous_digest;
  publish();
  return report;
}

void WorldModel::push_frame(Frame frame) { frames_.push(std::move(frame)); }

void WorldModel::record_decision(nlohmann::json decision) {
  nlohmann::json entry = {{"cycle", cycle_}, {"t", t_}, {"decision", decision}};
  decisions_.push_back(std::move(entry));
  ++decisions_recorded_;
  if (spec_.options.decision_history_limit && decisions_.size() > spec_.options.decision_history_limit) {
    decisions_.pop_front();
  }
  last_decision_ = std::make_shared<const nlohmann::json>(std::move(decision));
  last_decided_digest_ = digest_;
  publish();
}

void WorldModel::mark_decided() { last_decided_digest_ = digest_; }

bool WorldModel::changed_since_decision() const { return !last_decided_digest_ || *last_decided_digest_ != digest_; }

void WorldModel::set_error(std::string message) {
  error_ = std::move(message);
  publish();
}

void WorldModel::set_complete() {
  complete_ = true;
  publish();
}

std::optional<Value> WorldModel::value(std::string_view path) const {
  auto id = fields_.find(path);
  if (!id) return std::nullopt;
  return values_[*id];
}

std::uint64_t WorldModel::compute_digest() const {
  Fnv1a64 hash;
  hash.field("aura-digest-v1");
  auto put_value = [&](const Value& value) {
    if (value.kind() == Value::Kind::string) hash.field(value.as_string());
    else hash.field(value.to_string());
  };
  for (FieldId id : location_fields_) {
    hash.field("L");
    hash.field(fields_[id].entity);
    put_value(values_[id]);
  }
  if (robot_status_field_) {
    hash.field("R");
    put_value(values_[*robot_status_field_]);
  }
  for (FieldId id : step_fields_) {
    if (step_rank(values_[id]) == 2) {
      hash.field("S");
      hash.field(fields_[id].entity);
    }
  }
  if (phase_field_) {
    hash.field("P");
    put_value(values_[*phase_field_]);
  }
  for (FieldId id : watched_fields_) {
    hash.field("W");
    hash.field(fields_[id].path);
    put_value(values_[id]);
  }
  return hash.value();
}

std::shared_ptr<const WorldModel::SnapshotState> WorldModel::capture() const {
  auto state = std::make_shared<SnapshotState>();
  state->layout = layout_;
  state->cycle = cycle_;
  state->t = t_;
  state->values = values_;
  state->relations = relations_;
  state->extensions = extensions_;
  {
    std::lock_guard lock(stats_mutex_);
    state->stats = stats_;
  }
  state->results = results_;
  state->frames.reserve(frames_.size());
  for (std::size_t i = 0; i < frames_.size(); ++i) {
    const Frame& frame = frames_[i];
    state->frames.push_back({frame.index, frame.t, frame.width, frame.height, frame.source});
  }
  state->cycle_events = cycle_events_;
  state->last_decision = last_decision_;
  state->decisions_recorded = decisions_recorded_;
  state->complete = complete_;
  state->error = error_;
  state->digest = digest_;
  state->last_decided_digest = last_decided_digest_;
  return state;
}

nlohmann::json WorldModel::render(const SnapshotState& captured) {
  using json = nlohmann::json;
  const WorldSpec& spec = captured.layout->spec;
  const FieldTable& fields = captured.layout->fields;
  json out = json::object();
  out["cycle"] = captured.cycle;
  out["t"] = captured.t;
  out["task"] = spec.task;

  json state = json::object();
  json objects = json::object();
  json agents = json::object();
  json steps = json::object();
  for (const auto& object : spec.objects) objects[object.id] = {{"class", object.object_class}};
  for (const auto& agent : spec.agents) agents[agent.id] = {{"kind", agent.kind}};
  for (FieldId id = 0; id < fields.size(); ++id) {
    const Field& field = fields[id];
    const Value& value = captured.values[id];
    switch (field.section) {
      case Section::state: state[field.key] = value.to_json(); break;
      case Section::object: objects[field.entity][field.key] = value.to_json(); break;
      case Section::agent: agents[field.entity][field.key] = value.to_json(); break;
      case Section::step: steps[field.entity] = value.to_json(); break;
    }
  }
  json robot = json::object();
  if (!fields.robot_id().empty()) {
    robot = agents[fields.robot_id()];
    robot.erase("kind");
    robot["id"] = fields.robot_id();
  }

  json regions = json::object();
  for (const auto& region : spec.regions) {
    regions[region.id] = {{"kind", region.kind}, {"description", region.description}};
  }
  json relations = json::array();
  for (const auto& relation : captured.relations) relations.push_back(relation_json(relation));

  json monitors = json::object();
  for (const auto& [source, stats] : captured.stats) {
    json entry = {{"submitted", stats.submitted},
                  {"applied", stats.applied},
                  {"partial", stats.partially_applied},
                  {"rejected", stats.rejected},
                  {"stale_writes", stats.stale_writes}};
    if (auto latest = captured.results.find(source); latest != captured.results.end()) {
      const SourceResult& result = *latest->second;
      entry["t"] = result.t;
      entry["age_s"] = captured.t - result.t;
      entry["confidence"] = result.confidence;
      entry["cycle"] = result.cycle;
      entry["status"] = result.status;
      entry["result"] = result.patch;
    }
    if (!stats.last_rejection.empty()) entry["last_rejection"] = stats.last_rejection;
    monitors[source] = std::move(entry);
  }

  json frames = json::array();
  for (const auto& frame : captured.frames) {
    frames.push_back({{"index", frame.index}, {"t", frame.t}, {"width", frame.width}, {"height", frame.height},
                      {"source", frame.source}});
  }

  out["state"] = std::move(state);
  out["objects"] = std::move(objects);
  out["agents"] = std::move(agents);
  out["robot"] = std::move(robot);
  out["steps"] = std::move(steps);
  out["regions"] = std::move(regions);
  out["relations"] = std::move(relations);
  out["monitors"] = std::move(monitors);
  out["frames"] = std::move(frames);
  out["events"] = captured.cycle_events;
  out["extensions"] = *captured.extensions;
  out["last_decision"] = *captured.last_decision;
  out["decisions"] = captured.decisions_recorded;
  out["complete"] = captured.complete;
  out["error"] = captured.error;
  out["digest"] = digest_hex(captured.digest);
  out["last_decided_digest"] = captured.last_decided_digest ? digest_hex(*captured.last_decided_digest) : std::string();
  return out;
}

nlohmann::json WorldModel::to_json() const { return render(*capture()); }

void WorldModel::publish() {
  std::shared_ptr<const Snapshot> shared =
      std::make_shared<const Snapshot>(cycle_, t_, digest_, [state = capture()] { return render(*state); });
  history_.push(shared);
  std::lock_guard lock(publish_mutex_);
  published_ = std::move(shared);
}

}  // namespace aura::world
