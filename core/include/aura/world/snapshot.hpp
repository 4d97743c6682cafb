// aura/world/snapshot.hpp -- the world model as JSON, diffs between snapshots, and the
// bounded history of them.
//
// A Snapshot is immutable once published and shared (std::shared_ptr<const Snapshot>), so
// any thread may read it while the writer goes on. Its JSON schema is documented in
// docs/world-model.md ("Snapshot"); keys are sorted (nlohmann::json objects are ordered
// maps), so the same model state always serializes to the same bytes.
// LAZY. The writer publishes a snapshot every cycle but renders no JSON: a snapshot holds a
// renderer over a cheap copy of the model state and runs it once, on the first json() or
// text() from any thread (std::call_once); later calls return the same document.
// A diff is an RFC 6902 JSON Patch taking one snapshot's JSON to another's; apply_diff()
// applies it. SnapshotHistory keeps the last N snapshots and is safe to use from any thread.
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace aura::world {

class Snapshot {
 public:
  using Renderer = std::function<nlohmann::json()>;

  // Rendered on first use by `render`, which must not depend on anything that changes.
  Snapshot(std::uint64_t cycle, double t, std::uint64_t digest, Renderer render);
  // Already rendered.
  Snapshot(std::uint64_t cycle, double t, std::uint64_t digest, nlohmann::json json);

  Snapshot(const Snapshot&) = delete;
  Snapshot& operator=(const Snapshot&) = delete;

  const std::uint64_t cycle;
  const double t;
  const std::uint64_t digest;

  const nlohmann::json& json() const;
  std::string text() const { return json().dump(); }

 private:
  mutable std::once_flag rendered_;
  mutable Renderer render_;
  mutable nlohmann::json json_;
};

struct SnapshotDiff {
  std::uint64_t from_cycle = 0;
  std::uint64_t to_cycle = 0;
  nlohmann::json operations = nlohmann::json::array();  // RFC 6902

  bool empty() const { return operations.empty(); }
  // {"from_cycle": a, "to_cycle": b, "operations": [...]}
  nlohmann::json to_json() const;
};

SnapshotDiff diff(const Snapshot& from, const Snapshot& to);
// Throws nlohmann::json::exception when the operations do not fit `from`.
nlohmann::json apply_diff(const nlohmann::json& from, const SnapshotDiff& diff);

class SnapshotHistory {
 public:
  explicit SnapshotHistory(std::size_t capacity);

  // Adds a snapshot; one with the same cycle as the newest replaces it.
  void push(std::shared_ptr<const Snapshot> snapshot);
  std::shared_ptr<const Snapshot> latest() const;
  // nullptr when that cycle is older than the history or was never published.
  std::shared_ptr<const Snapshot> at_cycle(std::uint64_t cycle) const;
  // Oldest first.
  std::vector<std::shared_ptr<const Snapshot>> all() const;
  std::size_t size() const;
  std::size_t capacity() const { return capacity_; }

 private:
  std::size_t capacity_;
  mutable std::mutex mutex_;
  std::deque<std::shared_ptr<const Snapshot>> snapshots_;
};

}  // namespace aura::world
