// aura/runtime/operator_commands.hpp -- the operator's command lines of aura-host --stdin.
//
// A line that starts with "/" is a command, not an utterance:
//   /recover   RecoverRobot (clear a protective stop; POST /api/robot/recover)
//   /stop      StopRobot (POST /api/robot/stop; aura-host sends it to the executor at once,
//              RuntimeControl::stop_now, not through the cycle)
//   /teleop start | start cancel | end   Teleop start (cancel: a running skill first) / end
//   /label SKILL | end                   a labeled intervention starts / ends (Teleop)
// A line that starts with "//" is the utterance after the first "/". Any other "/word" is
// an error that names the known commands. Every other line is an Utterance.
#pragma once

#include <string>
#include <string_view>
#include <variant>

#include "aura/runtime/runtime_control.hpp"

namespace aura::runtime {

struct OperatorLineError {
  std::string message;
};

// `line` trimmed and non-empty; `channel` becomes the utterance's source.
std::variant<Command, OperatorLineError> parse_operator_line(std::string_view line, const std::string& channel);

}  // namespace aura::runtime
