// Fuzzes the chat-completion response parser: any bytes give a ChatResponse or a
// ModelError(bad_response), never a crash, another exception or a hang.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "aura/model/chat_response.hpp"
#include "aura/model/errors.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const auto response = aura::model::parse_chat_response(text);
    if (response.usage.total_tokens < 0) std::abort();
    try {
      (void)response.content_json();
    } catch (const aura::model::ModelError& error) {
      if (error.kind() != aura::model::ErrorKind::bad_response) std::abort();
    }
  } catch (const aura::model::ModelError& error) {
    if (error.kind() != aura::model::ErrorKind::bad_response) std::abort();
  }
  return 0;
}
