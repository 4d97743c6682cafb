// aura/runtime/run_outputs.hpp -- the files a run writes to --out DIR.
//
//   decisions.jsonl      one object per decision tick: t, cycle, decision, action, target,
//                        confidence, trace (and parameters, reason when given)
//   evidence.jsonl       every evidence submission: t, source, sequence, patch (refused,
//                        rejected: what the world model refused of it)
//   snapshots.jsonl      world snapshots at the configured rate
//   predicted_track.json the robot's skill runs as a track (DESIGN §9)
//   summary.json         cycles, monitor health and latency percentiles, decisions by type
// Durability: every JSONL line goes to the kernel whole, in one write(2) of the line and its
// newline, as it is produced, so a crash, abort or SIGKILL of the process loses nothing
// written and never leaves half a line. The files are fdatasync'ed at most every
// `sync_period` (and at the end), so a power loss loses at most that much. JSON files are
// written to FILE.tmp, synced and renamed over FILE: a reader sees the old or the new one.
// A write that fails (disk full) is logged once per file and the run goes on: a robot's
// supervisor does not stop for its log.
// Growth: evidence.jsonl stops at `evidence_max_bytes` (workflow_config outputs.
// evidence_max_mb); a row that would pass it is not written, counted per source
// (evidence_not_logged()) and logged once per source.
// THREAD: cycle thread only.
#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "aura/runtime/cycle_tap.hpp"

namespace aura::runtime {

class RunOutputs {
 public:
  // No directory: every write is a no-op. Throws std::runtime_error when it cannot create
  // the directory or a file.
  explicit RunOutputs(std::optional<std::filesystem::path> dir,
                      std::chrono::milliseconds sync_period = std::chrono::seconds(1));
  ~RunOutputs();
  RunOutputs(const RunOutputs&) = delete;
  RunOutputs& operator=(const RunOutputs&) = delete;

  void decision(const nlohmann::json& row) {
    if (tap_) tap_->row("decisions.jsonl", row);
    line(decisions_, row);
  }
  void evidence(const nlohmann::json& row);
  // Also hands every decision, evidence and snapshot row to `tap` (not owned; null: none).
  void set_tap(CycleTap* tap) { tap_ = tap; }
  void snapshot(const nlohmann::json& row) {
    if (tap_) tap_->row("snapshots.jsonl", row);
    line(snapshots_, row);
  }
  void write_json(const std::string& file, const nlohmann::json& value);
  void flush();  // fdatasync every JSONL file now

  void set_sync_period(std::chrono::milliseconds period) { sync_period_ = period; }
  std::chrono::milliseconds sync_period() const { return sync_period_; }
  void set_evidence_max_bytes(std::uint64_t max) { evidence_max_bytes_ = max; }
  std::uint64_t evidence_max_bytes() const { return evidence_max_bytes_; }
  std::uint64_t evidence_bytes() const { return evidence_.bytes; }
  // Rows of each source left out of evidence.jsonl because it reached its cap.
  const std::map<std::string, std::uint64_t>& evidence_not_logged() const { return not_logged_; }

  const std::optional<std::filesystem::path>& dir() const { return dir_; }

 private:
  struct File {
    std::filesystem::path path;
    int fd = -1;
    bool failed = false;  // a write failed and was logged
    std::uint64_t bytes = 0;  // written so far
  };

  void line(File& file, const nlohmann::json& row);
  void write_all(File& file, const std::string& data);
  void sync_if_due();
  File open(const std::string& name);

  std::optional<std::filesystem::path> dir_;
  std::chrono::milliseconds sync_period_;
  std::chrono::steady_clock::time_point last_sync_;
  File decisions_, evidence_, snapshots_;
  std::uint64_t evidence_max_bytes_ = std::uint64_t{512} << 20;
  std::map<std::string, std::uint64_t> not_logged_;
  CycleTap* tap_ = nullptr;
};

}  // namespace aura::runtime
