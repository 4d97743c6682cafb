// auraplug/sound/endpoint.hpp -- energy-based endpointing: cuts a 16 kHz mono stream into
// utterances.
//
// The stream is judged in 20 ms frames by their RMS level in dBFS. An utterance starts at
// the first frame above `threshold_dbfs` (with `pre_roll_s` of audio before it) and ends
// once `trailing_silence_s` of frames in a row are below it, or at `max_utterance_s`. One
// with less than `min_speech_s` of frames above the threshold is dropped (a click, a cough).
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <optional>
#include <vector>

namespace aura::sound {

struct EndpointConfig {
  double threshold_dbfs = -35.0;
  double min_speech_s = 0.2;
  double trailing_silence_s = 0.5;
  double max_utterance_s = 8.0;
  double pre_roll_s = 0.2;
};

class Endpointer {
 public:
  static constexpr std::size_t kFrame = 320;  // 20 ms at 16 kHz

  explicit Endpointer(EndpointConfig config);

  // Feeds samples (any count); returns the utterances that ended within them.
  std::vector<std::vector<std::int16_t>> push(const std::int16_t* samples, std::size_t count);
  // The utterance in progress at the end of the stream, if it is long enough.
  std::optional<std::vector<std::int16_t>> finish();

  // The level of one frame (or any run of samples), -100 for silence.
  static double dbfs(const std::int16_t* samples, std::size_t count);

 private:
  std::optional<std::vector<std::int16_t>> frame(const std::int16_t* f);
  std::optional<std::vector<std::int16_t>> cut();

  EndpointConfig config_;
  std::vector<std::int16_t> partial_;      // samples short of a frame
  std::deque<std::vector<std::int16_t>> pre_roll_;
  std::vector<std::int16_t> speech_;       // the utterance so far
  bool in_speech_ = false;
  std::size_t voiced_frames_ = 0;
  std::size_t silent_run_ = 0;
};

}  // namespace aura::sound
