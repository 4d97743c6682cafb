// aura/runtime/cycle_tap.hpp -- a passive listener beside the cycle (the episode recorder,
// aura/record/recorder_tap.hpp).
//
// The composition root puts one in RunOptions::tap; the runtime hands it every frame set it
// takes from the source (before pacing, so a recording holds every frame the source gave),
// every row it logs (decisions.jsonl, evidence.jsonl, snapshots.jsonl: the same rows --out
// writes, also when there is no --out), and the result once the run's outputs are finalized.
// Contract: the methods never throw and return quickly (a tap queues, it does not encode on
// the cycle); a tap that fails stops doing its own work and the run goes on.
// THREAD: the cycle thread only.
#pragma once

#include <memory>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

namespace aura::source {
struct FrameSet;
}

namespace aura::runtime {

struct RunResult;

class CycleTap {
 public:
  virtual ~CycleTap() = default;
  // A frame set as the source gave it (t: its media time in seconds).
  virtual void frames(const source::FrameSet& frames, double t) noexcept = 0;
  // A row of `file` ("decisions.jsonl" or "evidence.jsonl"), as RunOutputs gets it.
  virtual void row(std::string_view file, const nlohmann::json& row) noexcept = 0;
  // The robot said `text` (decided at `t`), `duration_s` long, when the run has a voice
  // (docs/voice.md): `wav`, its audio as the bytes of a WAV file (mono S16), encoded once on
  // the voice's thread and shared, never changed. The default ignores it.
  virtual void speech(const std::string& text, double t, double duration_s,
                      std::shared_ptr<const std::string> wav) noexcept {
    (void)text, (void)t, (void)duration_s, (void)wav;
  }
  // The run is over and its outputs are written (result.summary is summary.json).
  virtual void finished(const RunResult& result) noexcept = 0;
};

}  // namespace aura::runtime
