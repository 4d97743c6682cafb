// Fuzzes the sound monitor's WAV decoder: any bytes decode to samples or are refused with
// SoundError; nothing else escapes and nothing is read out of bounds.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "auraplug/sound/speech.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    (void)aura::sound::decode_wav_16k(std::vector<char>(data, data + size), "fuzz.wav");
  } catch (const aura::sound::SoundError&) {
  }
  return 0;
}
