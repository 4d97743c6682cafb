// Fuzzes the evidence-patch parser and the fold: arbitrary bytes as evidence text must be
// refused or applied, never crash, and leave a model whose snapshot and digest still build.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include <spdlog/spdlog.h>

#include "../../unit/world/hand_layup_fixture.hpp"
#include "aura/world/world_model.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static aura::world::WorldModel* model = [] {
    spdlog::set_level(spdlog::level::off);
    return new aura::world::WorldModel(aura::world::testing::hand_layup_spec());
  }();
  static std::uint64_t cycle = 0;
  std::string_view text(reinterpret_cast<const char*>(data), size);

  aura::world::ParsedPatch parsed = aura::world::parse_patch_text(model->fields(), text);
  for (const auto& write : parsed.writes) {
    // Every accepted write passes its own field's check again.
    if (!model->fields().check(write.field, write.value).value) __builtin_trap();
  }
  model->submit_text("fuzz", static_cast<double>(cycle), text);
  ++cycle;
  aura::world::CycleReport report = model->commit_cycle(cycle, static_cast<double>(cycle));
  if (report.digest != model->compute_digest()) __builtin_trap();
  (void)model->snapshot()->text();
  return 0;
}
