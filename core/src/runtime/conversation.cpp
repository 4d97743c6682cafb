#include "conversation.hpp"

#include <spdlog/spdlog.h>

#include "skill_ledger.hpp"

namespace aura::runtime {

Conversation::Conversation(const task::Task& task, const RunOptions& options, world::WorldModel& world,
                           RunOutputs& outputs, MonitorScheduler& scheduler, DecisionPipeline& decisions,
                           RuntimeControl& control)
    : options_(options),
      world_(world),
      outputs_(outputs),
      scheduler_(scheduler),
      decisions_(decisions),
      control_(control),
      voice_(task, options.out_dir, options.tap != nullptr),
      dialogue_(task.profile.workflow.dialogue, world, outputs) {}

void Conversation::after_act(const decision::Decision& d, double t) {
  using decision::DecisionType;
  if (d.type == DecisionType::speak || d.type == DecisionType::ask_human) {
    const std::string text = d.text();
    const bool question = d.type == DecisionType::ask_human;
    if (question && !dialogue_.ask(text, t)) return;  // asked already, still open: said once
    if (!voice_.enabled() || text.empty()) return;
    voice_.say(text, question ? "question" : "speech", t);
    if (voice_.audible())
      scheduler_.deliver({{"type", "robot_speech"}, {"text", text}, {"kind", question ? "question" : "speech"}});
    return;
  }
  dialogue_.decided(d, t);
}

void Conversation::cycle(double t) {
  for (const SpokenLine& line : voice_.take_spoken()) spoken(line, t);
  if (auto skill = dialogue_.expire(t)) {
    const CommandResult r = decisions_.execute(ExecuteSkill(*skill), t);
    spdlog::info("dialogue: the default '{}' {}: {}", *skill, r.ok ? "started" : "refused", r.message);
  }
}

void Conversation::finish(double t) {
  voice_.drain();
  for (const SpokenLine& line : voice_.take_spoken()) spoken(line, t);
}

void Conversation::spoken(const SpokenLine& line, double t) {
  nlohmann::json event = {{"type", "robot_spoken"}, {"text", line.text},         {"kind", line.kind},
                          {"said_t", line.t},       {"duration_s", line.duration_s}};
  if (line.wav) event["wav"] = line.wav->string();
  if (!line.error.empty()) event["error"] = line.error;
  apply_runtime_patch(world_, outputs_, {{"events", nlohmann::json::array({event})}}, t);
  if (voice_.audible()) scheduler_.deliver({{"type", "robot_speech_end"}, {"text", line.text}});
  if (!line.wav_data) return;
  if (options_.tap) options_.tap->speech(line.text, line.t, line.duration_s, line.wav_data);
  control_.publish_speech({0, line.text, line.kind, line.t, line.duration_s, line.wav_data});
}

}  // namespace aura::runtime
