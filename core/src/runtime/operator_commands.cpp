#include "aura/runtime/operator_commands.hpp"

#include <algorithm>

namespace aura::runtime {

std::variant<Command, OperatorLineError> parse_operator_line(std::string_view line, const std::string& channel) {
  if (line.empty() || line.front() != '/') return Command{Utterance{std::string(line), channel}};
  if (line.size() > 1 && line[1] == '/') return Command{Utterance{std::string(line.substr(1)), channel}};
  if (line == "/recover") return Command{RecoverRobot{}};
  if (line == "/stop") return Command{StopRobot{}};
  const std::string_view word = line.substr(0, line.find_first_of(" \t"));
  std::string_view rest = word.size() < line.size() ? line.substr(word.size()) : std::string_view();
  rest.remove_prefix(std::min(rest.find_first_not_of(" \t"), rest.size()));
  if (word == "/teleop") {
    if (rest == "start") return Command{Teleop{Teleop::Kind::start, "", false, channel}};
    if (rest == "start cancel") return Command{Teleop{Teleop::Kind::start, "", true, channel}};
    if (rest == "end") return Command{Teleop{Teleop::Kind::end, "", false, channel}};
    return OperatorLineError{"/teleop takes start, start cancel (cancel a running skill first) or end, found '" +
                             std::string(line) + "'"};
  }
  if (word == "/label") {
    if (rest == "end") return Command{Teleop{Teleop::Kind::label_end, "", false, channel}};
    if (!rest.empty() && rest.find_first_of(" \t") == std::string_view::npos)
      return Command{Teleop{Teleop::Kind::label_start, std::string(rest), false, channel}};
    return OperatorLineError{"/label takes one skill id (the intervention starts) or end, found '" + std::string(line) + "'"};
  }
  if (word == "/recover" || word == "/stop")
    return OperatorLineError{"operator command '" + std::string(word) + "' takes no arguments, found '" +
                             std::string(line) + "' (a line that starts with / is a command (known: /recover, /stop, /teleop, /label))"};
  return OperatorLineError{"unknown operator command '" + std::string(word) +
                           "': a line that starts with / is a command (known: /recover, /stop, /teleop, /label); start it with // "
                           "to say something that begins with /"};
}

}  // namespace aura::runtime
