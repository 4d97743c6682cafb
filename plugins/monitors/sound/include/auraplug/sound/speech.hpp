// auraplug/sound/speech.hpp -- speech: a WAV reader and a PocketSphinx recognizer over the
// task's JSGF grammar (auraplug/sound/interpret.hpp: commands, context statements and "stop").
// The recognised text is interpreted by interpret(), exactly as typed text is.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "auraplug/sound/interpret.hpp"
#include "aura/task/task.hpp"

namespace aura::sound {

class SoundError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// 16-bit PCM mono or stereo WAV, mixed to mono and resampled (linear) to 16 kHz. Throws
// SoundError naming the file and what is wrong.
std::vector<std::int16_t> read_wav_16k(const std::filesystem::path& file);
// The same from the file's bytes; `name` names it in errors.
std::vector<std::int16_t> decode_wav_16k(const std::vector<char>& bytes, const std::string& name);

struct Recognition {
  std::string text;  // "" when nothing matched
  double confidence = 0.0;
  std::optional<Command> command;
  std::optional<Context> context;
};

class Recognizer {
 public:
  explicit Recognizer(const task::Task& task);
  ~Recognizer();
  Recognizer(const Recognizer&) = delete;
  Recognizer& operator=(const Recognizer&) = delete;

  // Not thread-safe: one call at a time.
  Recognition recognize(const std::vector<std::int16_t>& pcm_16k);
  const Grammar& grammar() const { return grammar_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  Grammar grammar_;
};

}  // namespace aura::sound
