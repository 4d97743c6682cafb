// The intent monitor's own cost per call on tasks/hand_layup (the model call aside):
// validating a full answer, building the answer schema, rendering the prompt; and the
// replay monitor's scheduling of a one-hour episode's annotations.
#include <benchmark/benchmark.h>

#include "aura/eval/track.hpp"
#include "auraplug/intent/answer.hpp"
#include "auraplug/intent/prompt.hpp"
#include "auraplug/replay/replay.hpp"
#include "aura/task/loader.hpp"

namespace {

const aura::support::TaskModel& task() {
  static const auto model = aura::support::TaskModel::from_read_task(
      aura::task::to_read_task_json(aura::task::load_task(std::string(AURA_SOURCE_DIR) + "/tasks/hand_layup")));
  return model;
}

nlohmann::json full_answer() {
  nlohmann::json steps = nlohmann::json::object();
  int i = 0;
  for (const auto& s : task().steps) steps[s.id] = i++ < 8 ? "completed" : i == 9 ? "in_progress" : "pending";
  nlohmann::json state = nlohmann::json::object();
  for (const auto& [name, v] : task().variables)
    state[name] = v.type == "boolean" ? nlohmann::json(true)
                  : v.type == "enum"  ? nlohmann::json(v.values.front())
                                      : nlohmann::json(0);
  return {{"steps", steps}, {"current_action", task().steps[8].id}, {"next_action", task().steps[9].id},
          {"next_action_confidence", 0.8}, {"state", state}, {"reasoning", "the second sheet is being wetted"}};
}

void BM_ValidateAnswer(benchmark::State& st) {
  const auto answer = full_answer();
  const auto previous = aura::intent::Belief::initial(task());
  for (auto _ : st) benchmark::DoNotOptimize(aura::intent::validate_answer(answer, task(), previous));
}
BENCHMARK(BM_ValidateAnswer);

void BM_AnswerSchema(benchmark::State& st) {
  for (auto _ : st) benchmark::DoNotOptimize(aura::intent::answer_schema(task()));
}
BENCHMARK(BM_AnswerSchema);

void BM_RenderPrompt(benchmark::State& st) {
  const std::string previous = aura::intent::Belief::initial(task()).to_json().dump();
  for (auto _ : st) {
    benchmark::DoNotOptimize(aura::intent::render(
        aura::intent::kDefaultPrompt, {{"task", task().name}, {"sop", task().sop},
                                       {"steps", aura::intent::describe_steps(task())},
                                       {"state_schema", aura::intent::describe_state_schema(task())},
                                       {"previous_state", previous}, {"perception", ""}, {"frames", "4 frames"}}));
  }
}
BENCHMARK(BM_RenderPrompt);

// One hour: 3600 one-second steps cycling through the DAG, a keyframe every 10 s.
void BM_ReplayScheduleHour(benchmark::State& st) {
  aura::eval::Annotations a;
  a.duration = 3600.0;
  for (int i = 0; i < 3600; ++i)
    a.steps.push_back({task().steps[static_cast<std::size_t>(i) % task().steps.size()].id, i * 1.0, i + 1.0});
  for (int i = 0; i < 360; ++i) a.state_keyframes.push_back({i * 10.0, {{"layers_placed", i % 5}}});
  for (auto _ : st) {
    aura::replay::Replayer r(aura::replay::ReplayConfig{}, task());
    r.schedule_annotations(a);
    benchmark::DoNotOptimize(r.pending());
  }
}
BENCHMARK(BM_ReplayScheduleHour)->Unit(benchmark::kMillisecond);

}  // namespace
