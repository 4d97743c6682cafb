// conversation.hpp (private to aura_runtime) -- the robot's side of a spoken dialogue: its
// voice (robot_voice.hpp) and the context its questions open (dialogue.hpp), wired into
// the cycle (docs/voice.md).
//
// after_act() runs after every decision: a SPEAK or a new ASK_HUMAN question is queued on
// the voice and, when it is played aloud (output "alsa"), announced to the monitors
// ({"type": "robot_speech", "text", "kind"}: the sound monitor gates its microphone and
// tags the text as the robot's), and an answer
// closes the open question. cycle() runs once per cycle before the monitors: what the voice
// finished becomes a world event {"type": "robot_spoken", "text", "kind", "said_t",
// "duration_s", "wav"?, "error"?}, the monitors get {"type": "robot_speech_end", "text"}
// (when audible),
// the recorder and the API (RuntimeControl::publish_speech) the audio; a question past its deadline times out (its default skill, if
// any, is requested like an operator's). THREAD: cycle thread only.
#pragma once

#include "aura/runtime/cycle_tap.hpp"
#include "aura/runtime/runtime_control.hpp"
#include "aura/task/task.hpp"
#include "decision_pipeline.hpp"
#include "dialogue.hpp"
#include "monitor_scheduler.hpp"
#include "robot_voice.hpp"

namespace aura::runtime {

class Conversation {
 public:
  Conversation(const task::Task& task, const RunOptions& options, world::WorldModel& world, RunOutputs& outputs,
               MonitorScheduler& scheduler, DecisionPipeline& decisions, RuntimeControl& control);

  void after_act(const decision::Decision& d, double t);
  void cycle(double t);
  void finish(double t);  // waits for the voice's queue, then reports it

 private:
  void spoken(const SpokenLine& line, double t);

  const RunOptions& options_;
  world::WorldModel& world_;
  RunOutputs& outputs_;
  MonitorScheduler& scheduler_;
  DecisionPipeline& decisions_;
  RuntimeControl& control_;
  RobotVoice voice_;
  Dialogue dialogue_;
};

}  // namespace aura::runtime
