// Fuzzes the sound monitor's text interpreter (typed utterances come from the REST API and
// stdin): any bytes are read as a command, a context statement or neither, without
// throwing; a mapping names only the task's skills, objects and places.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "auraplug/sound/interpret.hpp"
#include "aura/task/loader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const aura::task::Task task = aura::task::load_task(std::string(AURA_SOURCE_DIR) + "/tasks/hand_layup");
  static const aura::sound::Grammar grammar = aura::sound::make_grammar(task, {});
  const auto m = aura::sound::interpret(grammar, std::string_view(reinterpret_cast<const char*>(data), size));
  if (m.command && !task.find_skill(m.command->skill)) std::abort();
  if (m.context && !task.scene.find_object(m.context->object)) std::abort();
  if (m.command && m.context) std::abort();
  return 0;
}
