// Fuzzes the streamed-answer readers: any bytes, cut into pieces at positions the input
// chooses, go through SseParser and StreamAssembler. They give an answer or a
// ModelError(bad_response), never a crash, another exception or a hang; the events do not
// depend on where the bytes were cut, and the deltas join to the assembled content.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>
#include <vector>

#include "aura/model/chat_stream.hpp"
#include "aura/model/errors.hpp"

namespace {

std::vector<std::string> events(std::string_view text, std::size_t piece) {
  aura::model::SseParser parser;
  std::vector<std::string> out;
  for (std::size_t at = 0; at < text.size(); at += piece)
    parser.feed(text.substr(at, piece), [&](std::string_view data) { out.emplace_back(data); });
  return out;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::size_t piece = 1 + data[0] % 16;
  const std::string_view text(reinterpret_cast<const char*>(data) + 1, size - 1);
  const std::vector<std::string> whole = events(text, text.size() + 1);
  if (events(text, piece) != whole) std::abort();
  aura::model::StreamAssembler assembler;
  std::string joined;
  try {
    for (const auto& event : whole) {
      if (const auto delta = assembler.add(event)) joined += *delta;
    }
    const auto response = assembler.response();
    if (response.content != joined) std::abort();
  } catch (const aura::model::ModelError& error) {
    if (error.kind() != aura::model::ErrorKind::bad_response) std::abort();
  }
  return 0;
}
