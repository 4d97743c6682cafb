// Fuzzes the twin's performer script: the input is a twin.json for tasks/hand_layup. JSON
// text goes through the same parse as load_script; anything but a Script or a
// DiagnosticError (a crash, a sanitizer report, another exception) is a finding.
#include <cstddef>
#include <cstdint>
#include <string>

#include "aura/task/loader.hpp"
#include "aura/twin/script.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const aura::task::Task task = aura::task::load_task(std::string(AURA_SOURCE_DIR) + "/tasks/hand_layup");
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(data, data + size);
  } catch (const nlohmann::json::exception&) {
    return 0;  // load_script reports this as a Diagnostic
  }
  try {
    (void)aura::twin::parse_script(doc, "twin.json", task);
  } catch (const aura::DiagnosticError&) {
  }
  return 0;
}
