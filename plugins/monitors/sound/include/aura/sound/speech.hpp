// aura/sound/speech.hpp -- spoken commands: a WAV reader, a JSGF grammar generated from
// the task, and a PocketSphinx recognizer over it.
//
// The grammar accepts "<verb> [me] the <object>" for every scene object that a transport
// skill moves away from its initial location (verbs: bring, fetch, get, hand), and "stop".
// An object id's underscores are spoken as spaces ("resin_bottle" = "resin bottle"); an
// object whose words the dictionary lacks is left out. Recognized text maps back to the
// skill and its item ("bring me the roller" -> move_roller_to_workplace, item roller).
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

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

struct Command {
  std::string phrase;  // "roller"
  std::string object;  // "roller"
  std::string skill;   // "move_roller_to_workplace"
};

struct Grammar {
  std::string jsgf;
  std::vector<Command> commands;
};

// `dictionary` = the words the recognizer knows (empty = do not filter).
Grammar make_grammar(const task::Task& task, const std::vector<std::string>& dictionary);

struct Recognition {
  std::string text;  // "" when nothing matched
  double confidence = 0.0;
  std::optional<Command> command;
};

class Recognizer {
 public:
  explicit Recognizer(const task::Task& task);
  ~Recognizer();
  Recognizer(const Recognizer&) = delete;
  Recognizer& operator=(const Recognizer&) = delete;

  Recognition recognize(const std::vector<std::int16_t>& pcm_16k);
  const Grammar& grammar() const { return grammar_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  Grammar grammar_;
};

}  // namespace aura::sound
