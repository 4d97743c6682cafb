// aura/export/lerobot.hpp -- episodes to a LeRobot dataset (v3.0 layout; docs/recording.md "Export").
//
// export_lerobot() reads each episode folder (the twin's shipped layout: workspace.mp4,
// joints.jsonl, annotations.json; or a recording's: workspace.mp4, signals.h5,
// annotations.json; wrist.mp4 where present) and writes OUT as a LeRobot dataset:
// meta/info.json, meta/stats.json, meta/tasks.parquet, meta/episodes/chunk-000/file-000.parquet,
// data/chunk-000/file-000.parquet (one row per video frame) and
// videos/<camera key>/chunk-000/file-<episode>.mp4 (the episode's MP4, copied as it is).
// The JSON is written here; the Parquet files by a Node script at the edge
// (tools/lerobot-parquet/write_parquet.mjs), run as a child process.
// Errors throw std::runtime_error naming the episode, the file and what was expected: a
// missing file, frame rates that differ, no robot samples, node or its npm packages missing.
// OUT must not exist or be empty. THREAD: any; no shared state.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace aura::exporter {

struct LeRobotExportOptions {
  std::vector<std::filesystem::path> episodes;
  std::filesystem::path out;
  // The task text of every episode; empty: the task folder's name (tasks/<name>/episodes/<ep>),
  // else the episode folder's name.
  std::string task;
  // The Parquet writer script; empty: $AURA_PARQUET_WRITER, else the source tree's
  // tools/lerobot-parquet/write_parquet.mjs.
  std::filesystem::path parquet_writer;
  std::string node = "node";  // the Node.js executable (looked up on PATH)
};

struct LeRobotExportSummary {
  std::size_t episodes = 0;
  std::size_t frames = 0;
  int fps = 0;
  std::vector<std::string> cameras;  // feature keys, e.g. observation.images.workspace
};

LeRobotExportSummary export_lerobot(const LeRobotExportOptions& options);

}  // namespace aura::exporter
