// aura/twin/episode.hpp -- `aura-host --task DIR --generate-episode OUT [--seed S]`.
//
// Runs the twin with the expert robot (robot=expert: the script's interventions) from the
// first tick to the end of its tail and writes an episode folder the offline pipeline reads
// like a recorded one:
//   workspace.mp4     the rendered frames (FFmpeg via cv::VideoWriter, fourcc mp4v)
//   annotations.json  duration, steps, state_keyframes, interventions (docs/evaluation.md)
//   events.jsonl      the step_state ground truth and the human's utterances, with "t"
//   joints.jsonl      the twin robot's joint state each frame: {"t", "q": [6], "gripper"}
// Deterministic: the same task, script and seed give the same frames, events and JSON.
#pragma once

#include <filesystem>
#include <ostream>

#include "aura/task/task.hpp"
#include "aura/twin/twin.hpp"

namespace aura::twin {

struct EpisodeSummary {
  std::uint64_t frames = 0;
  double duration_s = 0.0;
  std::size_t interventions = 0;
  std::size_t events = 0;
};

// Throws std::runtime_error (the folder or video cannot be written) or DiagnosticError (a
// bad twin.json). `options.robot` is forced to expert.
EpisodeSummary generate_episode(const task::Task& task, const std::filesystem::path& out, TwinOptions options,
                                const std::optional<std::filesystem::path>& script = std::nullopt);

// The host command: loads the task (with --set overrides), generates, prints a summary.
// Returns the exit code (0 ok, 1 write error, 2 bad input).
int generate_episode_command(const std::filesystem::path& task_dir, const std::vector<std::string>& overrides,
                             const std::string& profile, const std::filesystem::path& out,
                             std::optional<std::uint64_t> seed, const std::string& spec, std::ostream& out_stream,
                             std::ostream& err);

}  // namespace aura::twin
