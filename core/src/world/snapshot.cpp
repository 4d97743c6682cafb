// Snapshots: diffs (RFC 6902) and the bounded history.
#include "aura/world/snapshot.hpp"

#include <cstdio>
#include <stdexcept>

#include "aura/world/digest.hpp"

namespace aura::world {

std::string digest_hex(std::uint64_t digest) {
  char buffer[17];
  std::snprintf(buffer, sizeof buffer, "%016llx", static_cast<unsigned long long>(digest));
  return buffer;
}

Snapshot::Snapshot(std::uint64_t cycle, double t, std::uint64_t digest, Renderer render)
    : cycle(cycle), t(t), digest(digest), render_(std::move(render)) {}

Snapshot::Snapshot(std::uint64_t cycle, double t, std::uint64_t digest, nlohmann::json json)
    : cycle(cycle), t(t), digest(digest), json_(std::move(json)) {}

const nlohmann::json& Snapshot::json() const {
  std::call_once(rendered_, [this] {
    if (render_) json_ = render_();
    render_ = nullptr;  // release the captured state
  });
  return json_;
}

nlohmann::json SnapshotDiff::to_json() const {
  return {{"from_cycle", from_cycle}, {"to_cycle", to_cycle}, {"operations", operations}};
}

SnapshotDiff diff(const Snapshot& from, const Snapshot& to) {
  SnapshotDiff out;
  out.from_cycle = from.cycle;
  out.to_cycle = to.cycle;
  out.operations = nlohmann::json::diff(from.json(), to.json());
  return out;
}

nlohmann::json apply_diff(const nlohmann::json& from, const SnapshotDiff& diff) {
  return from.patch(diff.operations);
}

SnapshotHistory::SnapshotHistory(std::size_t capacity) : capacity_(capacity) {
  if (capacity == 0) throw std::invalid_argument("snapshot history: capacity must be at least 1");
}

void SnapshotHistory::push(std::shared_ptr<const Snapshot> snapshot) {
  std::lock_guard lock(mutex_);
  if (!snapshots_.empty() && snapshots_.back()->cycle == snapshot->cycle) {
    snapshots_.back() = std::move(snapshot);
    return;
  }
  snapshots_.push_back(std::move(snapshot));
  while (snapshots_.size() > capacity_) snapshots_.pop_front();
}

std::shared_ptr<const Snapshot> SnapshotHistory::latest() const {
  std::lock_guard lock(mutex_);
  return snapshots_.empty() ? nullptr : snapshots_.back();
}

std::shared_ptr<const Snapshot> SnapshotHistory::at_cycle(std::uint64_t cycle) const {
  std::lock_guard lock(mutex_);
  for (auto it = snapshots_.rbegin(); it != snapshots_.rend(); ++it) {
    if ((*it)->cycle == cycle) return *it;
  }
  return nullptr;
}

std::vector<std::shared_ptr<const Snapshot>> SnapshotHistory::all() const {
  std::lock_guard lock(mutex_);
  return {snapshots_.begin(), snapshots_.end()};
}

std::size_t SnapshotHistory::size() const {
  std::lock_guard lock(mutex_);
  return snapshots_.size();
}

}  // namespace aura::world
