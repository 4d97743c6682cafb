// libFuzzer target: every evaluation input parser on arbitrary bytes. A parser may refuse
// the input only with aura::DiagnosticError; whatever it accepts must be scorable, and the
// scores must stay in [0, 1].
#include <cstddef>
#include <cstdint>
#include <string>

#include "aura/eval/alternatives.hpp"
#include "aura/eval/ascore.hpp"
#include "aura/eval/baselines.hpp"
#include "aura/eval/decisions.hpp"
#include "aura/eval/intent.hpp"
#include "aura/eval/track.hpp"

namespace {
void require(bool condition) {
  if (!condition) __builtin_trap();
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace aura::eval;
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const nlohmann::json document = parse_json_text(text, "fuzz.json");
    try {
      const Track track = parse_track(document, "fuzz.json");
      require(validate_track(track, "fuzz.json").empty());
      require(parse_track(to_json(track), "round trip") == track);
      if (!track.disjunctions.empty()) {
        // Alternatives: whatever is accepted scores in [0, 1], and the best schedule is at
        // least as good as the first one (the plain track of every first alternative).
        require(schedule_count(track) <= kMaxSchedules);
        if (validate_ground_truth(track, "fuzz.json").empty() && schedule_count(track) <= 64) {
          const Track first = resolve_schedule(track, std::vector<std::size_t>(track.disjunctions.size(), 0));
          require(first.disjunctions.empty() && validate_track(first, "first").empty());
          const AScoreResult best = compute_ascore(track, first);
          require(best.a_score >= 0.0 && best.a_score <= 1.0 + 1e-9);
          require(best.alternatives.size() == track.disjunctions.size());
          require(compute_ascore(first, first).a_score <= best.a_score + 1e-12);
          const Baselines baselines = compute_baselines(chosen_schedule(track, best), first);
          require(baselines.p_agree >= 0.0 && baselines.p_agree <= 1.0 + 1e-9);
        }
      } else if (validate_ground_truth(track, "fuzz.json").empty()) {
        const AScoreResult self = compute_ascore(track, track);
        require(self.a_score >= 0.0 && self.a_score <= 1.0 + 1e-9);
        const AScoreResult silent = compute_ascore(track, Track{track.duration, {}});
        require(silent.a_score >= 0.0 && silent.a_score <= self.a_score + 1e-9);
        const Baselines baselines = compute_baselines(track, track);
        require(baselines.p_agree >= 0.0 && baselines.p_agree <= 1.0 + 1e-9);
      }
    } catch (const aura::DiagnosticError&) {
    }
    try {
      const Annotations annotations = parse_annotations(document, "fuzz.json");
      if (!annotations.steps.empty()) (void)intent_ground_truth(annotations, annotations.duration / 2.0);
    } catch (const aura::DiagnosticError&) {
    }
  } catch (const aura::DiagnosticError&) {
  }
  try {
    const auto ticks = parse_decision_log(text, "fuzz.jsonl");
    double last = 0.0;
    for (const auto& tick : ticks) last = tick.t;
    const Track merged = merge_ticks(ticks, last + 1.0);
    require(validate_track(merged, "merged").empty());
  } catch (const aura::DiagnosticError&) {
  }
  try {
    (void)parse_intent_log(text, "fuzz.jsonl");
  } catch (const aura::DiagnosticError&) {
  }
  return 0;
}
