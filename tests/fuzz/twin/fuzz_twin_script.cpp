// Fuzzes the twin's performer script: the input is a twin.json for tasks/hand_layup. JSON
// text goes through aura/json/parse.hpp as in load_script; anything but a Script or a
// DiagnosticError (a crash, a sanitizer report, another exception) is a finding.
#include <cstddef>
#include <cstdint>
#include <string>

#include "aura/json/parse.hpp"
#include "aura/task/loader.hpp"
#include "aura/twin/script.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const aura::task::Task task = aura::task::load_task(std::string(AURA_SOURCE_DIR) + "/tasks/hand_layup");
  std::vector<aura::Diagnostic> diagnostics;
  const auto doc = aura::json::parse_text(std::string_view(reinterpret_cast<const char*>(data), size), "twin.json",
                                          diagnostics);
  if (!doc) return 0;  // load_script reports this as a Diagnostic
  try {
    (void)aura::twin::parse_script(*doc, "twin.json", task);
  } catch (const aura::DiagnosticError&) {
  }
  return 0;
}
