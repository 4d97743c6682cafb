#include "aura/runtime/runtime_services.hpp"

#include <algorithm>
#include <tuple>

#include <spdlog/spdlog.h>

namespace aura::runtime {

namespace {
spdlog::level::level_enum to_spdlog(aura_log_level level) {
  switch (level) {
    case AURA_LOG_TRACE: return spdlog::level::trace;
    case AURA_LOG_DEBUG: return spdlog::level::debug;
    case AURA_LOG_INFO: return spdlog::level::info;
    case AURA_LOG_WARN: return spdlog::level::warn;
    default: return spdlog::level::err;
  }
}
}  // namespace

nlohmann::json EvidenceRecord::to_json() const {
  nlohmann::json row = {{"t", t}, {"source", source}, {"sequence", sequence}, {"patch", patch}};
  if (!refused.empty()) row["refused"] = refused;
  if (rejected) row["rejected"] = true;
  return row;
}

RuntimeServices::RuntimeServices(world::WorldModel& world, const RunClock& clock, std::string task_json,
                                 std::string run_json)
    : world_(world), clock_(clock), task_json_(std::move(task_json)), run_json_(std::move(run_json)) {}

void RuntimeServices::log(const std::string& instance, aura_log_level level, std::string_view message) {
  spdlog::log(to_spdlog(level), "[{}] {}", instance, message);
}

std::int64_t RuntimeServices::now_ns() { return clock_.now_ns(); }

aura_status RuntimeServices::emit_evidence(const std::string& instance, nlohmann::json patch) {
  EvidenceRecord record{instance, clock_.now_s(), 0, std::move(patch)};
  std::unique_lock lock(mutex_);
  if (!within_rate(instance, record.t)) return AURA_BUSY;
  record.sequence = ++sequence_[instance];
  if (auto it = deferring_.find(instance); it != deferring_.end()) {
    record.t = it->second;
    deferred_[instance].push_back(DeferredEvidence{it->second, std::move(record)});
    return AURA_OK;
  }
  lock.unlock();
  submit(std::move(record));
  return AURA_OK;
}

void RuntimeServices::submit(EvidenceRecord record) {
  world::Evidence evidence;
  evidence.source = record.source;
  evidence.t = record.t;
  evidence.sequence = record.sequence;
  evidence.patch = record.patch;
  const world::SubmitResult screened = world_.submit(std::move(evidence));
  for (const auto& rejection : screened.rejections) record.refused.push_back(rejection.to_json());
  for (const auto& refusal : screened.not_owned) record.refused.push_back(refusal.to_json());
  record.rejected = screened.refused_whole;
  std::lock_guard lock(mutex_);
  log_.push_back(std::move(record));
}

std::string RuntimeServices::read_world() {
  auto snapshot = world_.snapshot();
  if (!snapshot) return "{}";
  std::lock_guard lock(snapshot_mutex_);
  if (snapshot.get() != snapshot_identity_.get()) {
    snapshot_text_ = snapshot->text();
    snapshot_identity_ = snapshot;
  }
  return snapshot_text_;
}

std::string RuntimeServices::read_task() { return task_json_; }

std::string RuntimeServices::read_run() { return run_json_; }

aura_status RuntimeServices::model_chat(const std::string& instance, std::string_view request_json,
                                        std::string& response) {
  ModelChatFn fn;
  {
    std::lock_guard lock(mutex_);
    fn = model_chat_;
  }
  if (!fn) return AURA_NOT_SUPPORTED;
  try {
    return fn(instance, request_json, response);
  } catch (const std::exception& e) {
    spdlog::warn("[{}] model call failed: {}", instance, e.what());
    return AURA_ERROR;
  }
}

void RuntimeServices::run_finished(const std::string& instance, std::uint64_t /*run*/,
                                   std::int32_t /*state*/, std::string_view /*message*/) {
  std::lock_guard lock(mutex_);
  finished_runs_.insert(instance);
}

void RuntimeServices::set_model_chat(ModelChatFn fn) {
  std::lock_guard lock(mutex_);
  model_chat_ = std::move(fn);
}

void RuntimeServices::begin_deferral(const std::string& instance, double release_t) {
  std::lock_guard lock(mutex_);
  deferring_[instance] = release_t;
}

std::vector<DeferredEvidence> RuntimeServices::end_deferral(const std::string& instance) {
  std::lock_guard lock(mutex_);
  deferring_.erase(instance);
  auto node = deferred_.extract(instance);
  return node.empty() ? std::vector<DeferredEvidence>{} : std::move(node.mapped());
}

void RuntimeServices::submit_from(const std::string& source, double t, nlohmann::json patch) {
  EvidenceRecord record{source, t, 0, std::move(patch)};
  {
    std::lock_guard lock(mutex_);
    record.sequence = ++sequence_[source];
  }
  submit(std::move(record));
}

void RuntimeServices::release(DeferredEvidence deferred) {
  deferred.record.t = deferred.release_t;
  submit(std::move(deferred.record));
}

std::vector<EvidenceRecord> RuntimeServices::take_evidence_log() {
  std::vector<EvidenceRecord> out;
  {
    std::lock_guard lock(mutex_);
    out.swap(log_);
  }
  std::stable_sort(out.begin(), out.end(), [](const EvidenceRecord& a, const EvidenceRecord& b) {
    return std::tie(a.t, a.source, a.sequence) < std::tie(b.t, b.source, b.sequence);
  });
  return out;
}

bool RuntimeServices::RateLimit::take(double t) {
  const double capacity = std::max(per_s, 1.0);  // one second's worth, at least one patch
  if (!started) {
    started = true;
    tokens = capacity;
    last_t = t;
  }
  if (t > last_t) {
    tokens = std::min(capacity, tokens + (t - last_t) * per_s);
    last_t = t;
  }
  if (tokens >= 1.0) {
    tokens -= 1.0;
    return true;
  }
  ++refused;
  return false;
}

bool RuntimeServices::within_rate(const std::string& instance, double t) {
  const auto it = rate_limits_.find(instance);
  if (it == rate_limits_.end() || it->second.per_s <= 0) return true;
  if (it->second.take(t)) return true;
  if (it->second.refused == 1) {
    spdlog::warn("[{}] evidence over the limit of {} patches a second (workflow_config max_evidence_hz) is refused "
                 "with AURA_BUSY; further refusals are counted in summary.json, not logged",
                 instance, it->second.per_s);
  }
  return false;
}

void RuntimeServices::limit_evidence_rate(const std::string& instance, double per_s) {
  std::lock_guard lock(mutex_);
  RateLimit limit;
  limit.per_s = std::max(per_s, 0.0);
  rate_limits_[instance] = limit;
}

std::map<std::string, std::uint64_t> RuntimeServices::rate_limited() const {
  std::lock_guard lock(mutex_);
  std::map<std::string, std::uint64_t> out;
  for (const auto& [name, limit] : rate_limits_) out[name] = limit.refused;
  return out;
}

std::set<std::string> RuntimeServices::take_finished_runs() {
  std::lock_guard lock(mutex_);
  std::set<std::string> out;
  out.swap(finished_runs_);
  return out;
}

}  // namespace aura::runtime
