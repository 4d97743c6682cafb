// libFuzzer target: the study file loader (aura/eval/study.hpp) on arbitrary bytes. It may
// refuse the input only with aura::DiagnosticError; whatever it accepts is a study the
// runner can lay out (every table has intent sources, a latency table its latencies), and
// its tables render.
#include <cstddef>
#include <cstdint>
#include <string>

#include "aura/eval/study.hpp"
#include "aura/eval/track.hpp"
#include "aura/json/diagnostic.hpp"

namespace {
void require(bool condition) {
  if (!condition) __builtin_trap();
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace aura::eval;
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const Study study = parse_study(parse_json_text(text, "fuzz.json"), "fuzz.json", "base");
    require(!study.episodes.empty() && !study.tables.empty());
    for (const auto& table : study.tables) {
      require(!table.intent.empty() && !table.previous_state.empty() && !table.perception.empty());
      require(table.kind != StudyTable::Kind::latency || !table.latency_s.empty());
      require(table.kind == StudyTable::Kind::latency || table.plot.empty());
      // A result of every condition n/a renders: one row per condition, one cell per episode.
      StudyTableResult result{&table, {}};
      for (IntentSource source : table.intent) {
        StudyRow row{source, Memory::none, true, table.latency_s.empty() ? 0.0 : table.latency_s.front(), {}};
        row.cells.assign(study.episodes.size(), StudyCell{StudyCell::Status::not_applicable, "fuzz", 0, 0, 0, {}});
        result.rows.push_back(row);
      }
      require(format_study_table(study, result).find("n/a: fuzz") != std::string::npos);
    }
  } catch (const aura::DiagnosticError&) {
  }
  return 0;
}
