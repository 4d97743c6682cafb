// libFuzzer target for the .prog parser: any input must give either a Program or
// diagnostics with a location -- never a crash, a hang or both.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "aura/action/program.hpp"

namespace {

const aura::action::NamedPositions& positions() {
  static const aura::action::NamedPositions p = aura::action::NamedPositions::from_json(
      nlohmann::json::parse(R"({"positions": {"home": {"joints": [0, -1.57, 1.57, -1.57, -1.57, 0]},
        "drop": {"pose": {"position": [-0.45, 0.1, 0.25], "orientation": [0, 0.7071068, 0.7071068, 0]}}}})"),
      "fuzz");
  return p;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  aura::action::ParseOptions options;
  options.positions = &positions();
  options.parameters = std::map<std::string, std::string>{{"item", "home"}, {"d", "0.1"}, {"list", "[0, 0, 1]"}};
  // Sub-programs: "sub" calls back into the input itself, so call cycles are exercised.
  options.resolver = [&text](const std::string& name, const std::string&) -> std::optional<std::pair<std::string, std::string>> {
    if (name == "self") return std::make_pair(std::string("fuzz.prog"), text);
    if (name == "sub") return std::make_pair(std::string("sub.prog"), text);
    return std::nullopt;
  };
  const aura::action::ParseResult r = aura::action::parse_program(text, "fuzz.prog", options);
  if (r.ok() == !r.diagnostics.empty()) std::abort();
  for (const auto& d : r.diagnostics)
    if (d.line <= 0 || d.message.empty()) std::abort();
  // Template mode too.
  options.parameters = std::nullopt;
  (void)aura::action::parse_program(text, "fuzz.prog", options);
  return 0;
}
