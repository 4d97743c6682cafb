// aura/site/cell_book.hpp -- what aura-site knows of each cell, from the cells' MQTT topics.
//
// A CellBook takes the messages of <prefix>/<cell>/{status,decisions,snapshot} (the topics
// `aura-host --mqtt-publish` publishes, docs/distributed.md) and keeps per cell: its state
// (the last status's "online" | "running" | "finished" | "offline"; "unknown" before any
// status), the last status, the last `decisions_kept` decisions, a summary of the last
// snapshot, message counts per topic and when the last message came. A cell in neither
// "finished" nor "offline" whose last message is older than `stale_after_s` is stale.
// An "offline" status (the will: {"cell", "state"}) is merged into the last status, so
// the run's last t, frames and decisions stay shown. An empty retained status (the
// broker's retained message cleared) forgets the cell.
// Malformed messages are counted per cell and logged (the first of each cell at warn).
// THREAD: every member is safe from any thread (one mutex).
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <map>
#include <mutex>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "aura/mqtt/client.hpp"

namespace aura::site {

struct CellBookOptions {
  std::string prefix = "aura";
  std::size_t decisions_kept = 20;
  double stale_after_s = 10.0;
};

class CellBook {
 public:
  using Clock = std::chrono::steady_clock;

  explicit CellBook(CellBookOptions options);

  // One message, received at `now`. Messages on other topics are ignored.
  void add(const mqtt::Message& message, Clock::time_point now);

  // Every cell (cell_json), sorted by name.
  nlohmann::json cells_json(Clock::time_point now) const;
  // {"cell", "state", "stale", "age_s", "status", "counts": {"status", "decisions",
  // "snapshot", "invalid"}, "last_invalid", "last_decision", "decisions", "snapshot"};
  // nullopt for a cell never seen (or forgotten).
  std::optional<nlohmann::json> cell_json(const std::string& cell, Clock::time_point now) const;
  // Messages taken (any cell, any topic, malformed ones included).
  std::uint64_t messages() const;

  const CellBookOptions& options() const { return options_; }

 private:
  struct Cell {
    std::string state = "unknown";
    nlohmann::json status;                 // the last valid status, null before one
    std::deque<nlohmann::json> decisions;  // the last decisions_kept, oldest first
    nlohmann::json snapshot;               // summary of the last snapshot, null before one
    Clock::time_point last_message{}, last_snapshot{};
    std::uint64_t status_count = 0, decision_count = 0, snapshot_count = 0, invalid_count = 0;
    std::string last_invalid;
  };

  // The reason a message is malformed, or "" when it was taken.
  std::string take(const std::string& name, Cell& cell, const std::string& leaf, const nlohmann::json& body,
                   Clock::time_point now);
  nlohmann::json to_json(const std::string& name, const Cell& cell, Clock::time_point now) const;

  CellBookOptions options_;
  mutable std::mutex mutex_;  // the members below
  std::map<std::string, Cell> cells_;
  std::uint64_t messages_ = 0;
};

// The snapshot's summary: "t", "cycle", "task", "robot_status", "phase" (the state's
// current_phase), "steps_completed", "steps_in_progress", "steps_total", "complete",
// "error"; each only when the snapshot has it with the expected type.
nlohmann::json snapshot_summary(const nlohmann::json& snapshot);

}  // namespace aura::site
