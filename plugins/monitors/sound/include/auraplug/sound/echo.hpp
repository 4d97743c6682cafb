// auraplug/sound/echo.hpp -- the robot's own voice is not the person's utterance (docs/voice.md
// "Echo suppression").
//
// The runtime tells the monitor when the robot starts and ends an utterance
// ({"type": "robot_speech", "text"} and {"type": "robot_speech_end", "text"}). Two checks,
// both on recognised audio only (typed text is never an echo):
//  - the gate: anything heard from the start until `tail_s` after the end is dropped;
//  - the tag: text of three words or more that occurs, word for word, in something the
//    robot said within `window_s` is dropped (a late echo, or audio that reached the
//    recogniser after the gate closed). Shorter text is never tagged: an answer ("the
//    hardener", "yes") naturally repeats words of the question.
// THREAD: every method takes the filter's lock (the capture thread and on_event).
#pragma once

#include <deque>
#include <mutex>
#include <string>
#include <string_view>

namespace aura::sound {

struct EchoConfig {
  bool suppress = true;
  double tail_s = 0.5;
  double window_s = 10.0;
};

class EchoFilter {
 public:
  explicit EchoFilter(EchoConfig config) : config_(config) {}
  void robot_started(std::string text, double now);
  void robot_ended(double now);
  // Why `text`, recognised at `now`, is the robot's own speech; "" when it is not.
  std::string echo(std::string_view text, double now);
  const EchoConfig& config() const { return config_; }

 private:
  struct Said {
    std::string text;
    double t;
  };
  EchoConfig config_;
  std::mutex mutex_;
  int speaking_ = 0;          // utterances started and not ended
  double gate_until_ = -1e300;
  std::deque<Said> said_;
};

}  // namespace aura::sound
