// The .prog parser's statements (program_parser.hpp): lines, instructions, if/elif/else/end
// with their jumps, and call, which inlines a sub-program.
#include "program_parser.hpp"

#include <algorithm>
#include <cmath>

namespace aura::action::detail {

void Parser::parse(std::string_view text, const std::string& file, const std::string& program, const Parameters* parameters, std::vector<std::string>& call_stack) {
  Context ctx{file, program, parameters, call_stack, {}, 0};
  std::size_t pos = 0;
  while (pos <= text.size()) {
    std::size_t eol = text.find('\n', pos);
    if (eol == std::string_view::npos) eol = text.size();
    ++ctx.line;
    std::string_view line = text.substr(pos, eol - pos);
    const std::size_t hash = line.find('#');
    if (hash != std::string_view::npos) line = line.substr(0, hash);
    const Span s = trim({line, 1});
    if (!s.text.empty()) statement(ctx, s);
    if (eol == text.size()) break;
    pos = eol + 1;
  }
  for (const Block& b : ctx.blocks)
    error(ctx, b.line, b.column, "'if' is never closed, expected 'end'");
}

void Parser::statement(Context& ctx, Span s) {
  std::size_t n = 0;
  while (n < s.text.size() && is_word_char(s.text[n])) ++n;
  const std::string_view word = s.text.substr(0, n);
  const Span rest = trim({s.text.substr(n), s.column + static_cast<int>(n)});
  if (word.empty()) {
    error(ctx, s.column, "found " + quote(s.text) + ", expected an instruction (" + kInstructionList + ")");
    return;
  }
  if (word == "if") return open_if(ctx, s);
  if (word == "elif") return elif(ctx, s);
  if (word == "else") return otherwise(ctx, s, rest);
  if (word == "end") return close_if(ctx, s, rest);
  if (word == "call") return call(ctx, s, rest);

  // NAME or NAME(args)
  Span inside{std::string_view(), rest.column + 1};
  bool has_parens = false;
  if (!rest.text.empty()) {
    if (rest.text.front() != '(') {
      error(ctx, rest.column, "found " + quote(rest.text) + " after " + quote(word) + ", expected '('");
      return;
    }
    const std::size_t close = matching_paren(rest.text);
    if (close == std::string_view::npos) {
      error(ctx, rest.column, "found an unclosed '(', expected ')'");
      return;
    }
    const Span after = trim({rest.text.substr(close + 1), rest.column + static_cast<int>(close) + 1});
    if (!after.text.empty()) {
      error(ctx, after.column, "found " + quote(after.text) + " after ')', expected the end of the line");
      return;
    }
    inside = {rest.text.substr(1, close - 1), rest.column + 1};
    has_parens = true;
  }
  instruction(ctx, s, word, inside, has_parens);
}

std::size_t Parser::matching_paren(std::string_view t) {
  int depth = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i] == '(') ++depth;
    if (t[i] == ')' && --depth == 0) return i;
  }
  return std::string_view::npos;
}

void Parser::instruction(Context& ctx, Span s, std::string_view word, Span inside, bool has_parens) {
  const Invocation in{s, word, inside, has_parens};
  for (const char* motion_word : {"movetojoint", "movej", "movetopose", "movel", "moverelative"})
    if (word == motion_word) return motion(ctx, in);
  for (const char* setting_word : {"wait", "gripper", "opengripper", "closegripper", "set_speed", "compliant", "stop"})
    if (word == setting_word) return setting(ctx, in);
  error(ctx, s.column, "unknown instruction " + quote(word) + ", expected one of " + kInstructionList);
}

std::optional<std::vector<Parser::Arg>> Parser::args_of(const Context& ctx, const Invocation& in, std::size_t min, std::size_t max) {
  if (!in.has_parens && min > 0) {
    error(ctx, in.s.column, std::string(in.word) + " needs arguments in parentheses");
    return std::nullopt;
  }
  return arguments(ctx, in.word, in.inside, min, max, in.s.column);
}

void Parser::motion(Context& ctx, const Invocation& in) {
  if (in.word == "movetojoint" || in.word == "movej") {
    const auto args = args_of(ctx, in, 1, 2);
    if (!args) return;
    const Arg& a = (*args)[0];
    std::optional<bool> plan;
    if (args->size() == 2 && !plan_argument(ctx, (*args)[1], plan)) return;
    if (in.word == "movej" && !a.text.empty() && a.text.front() != '[') {
      if (!known_name(ctx, a, "joint position")) return;
      MoveNamedJoints m;
      m.name = a.text;
      m.plan = plan;
      emit(ctx, std::move(m), in.s.column, display(ctx, in.s));
      return;
    }
    if (const auto q = joints(ctx, a)) {
      MoveJoints m;
      m.target = *q;
      m.plan = plan;
      emit(ctx, std::move(m), in.s.column, display(ctx, in.s));
    }
    return;
  }
  if (in.word == "movetopose" || in.word == "movel") {
    if (in.word == "movel" && in.has_parens) {
      const auto parts = split(ctx, in.inside);
      if (!parts) return;
      if (parts->size() == 1 && !(*parts)[0].text.empty() && (*parts)[0].text.front() == '[')
        return error(ctx, in.s.column, "movel takes a position name or 2 arguments ([x, y, z], [qw, qx, qy, qz]), found 1");
      if (parts->size() == 1) {
        const auto args = args_of(ctx, in, 1, 1);
        if (!args) return;
        if (known_name(ctx, (*args)[0], "Cartesian position")) emit(ctx, MoveNamedPose{(*args)[0].text}, in.s.column, display(ctx, in.s));
        return;
      }
    }
    const auto args = args_of(ctx, in, 2, 2);
    if (!args) return;
    if (const auto p = pose(ctx, (*args)[0], (*args)[1])) emit(ctx, MovePose{*p}, in.s.column, display(ctx, in.s));
    return;
  }
  if (in.word == "moverelative") {
    const auto args = args_of(ctx, in, 3, 3);
    if (!args) return;
    return move_relative(ctx, *args, in.s.column, display(ctx, in.s));
  }
}

bool Parser::plan_argument(const Context& ctx, const Arg& a, std::optional<bool>& plan) {
  const std::size_t eq = a.text.find('=');
  const Span key = trim({std::string_view(a.text).substr(0, eq == std::string::npos ? 0 : eq), a.column});
  const Span value = eq == std::string::npos ? Span{} : trim({std::string_view(a.text).substr(eq + 1), a.column + static_cast<int>(eq) + 1});
  if (key.text != "plan") {
    error(ctx, a.column, "found " + shown(a.text) + ", expected plan=true or plan=false as the second argument");
    return false;
  }
  if (a.deferred) return true;  // plan={key} in a template: the value is checked when it is known
  if (value.text != "true" && value.text != "false") {
    error(ctx, value.column, "found " + shown(value.text) + " for plan, expected true or false");
    return false;
  }
  plan = value.text == "true";
  return true;
}

void Parser::setting(Context& ctx, const Invocation& in) {
  if (in.word == "wait") {
    const auto args = args_of(ctx, in, 1, 1);
    if (!args) return;
    if ((*args)[0].deferred) return (void)emit(ctx, Wait{}, in.s.column, display(ctx, in.s));
    const auto v = number(ctx, (*args)[0], "a duration in seconds");
    if (!v) return;
    if (*v < 0) return error(ctx, (*args)[0].column, "found " + format_number(*v) + " s, expected a duration >= 0");
    if (*v > kMaxWaitSeconds)
      return error(ctx, (*args)[0].column,
                   "found " + format_number(*v) + " s, expected a duration of at most " + format_number(kMaxWaitSeconds) + " s");
    emit(ctx, Wait{*v}, in.s.column, display(ctx, in.s));
    return;
  }
  if (in.word == "gripper") {
    const auto args = args_of(ctx, in, 1, 1);
    if (!args) return;
    if ((*args)[0].deferred) return (void)emit(ctx, SetGripper{}, in.s.column, display(ctx, in.s));
    const auto v = number(ctx, (*args)[0], "a gripper closure in [0, 1]");
    if (!v) return;
    if (*v < 0 || *v > 1)
      return error(ctx, (*args)[0].column,
                   "found gripper value " + format_number(*v) + ", expected a closure in [0, 1] (0 open, 1 closed)");
    emit(ctx, SetGripper{*v}, in.s.column, display(ctx, in.s));
    return;
  }
  if (in.word == "opengripper" || in.word == "closegripper") {
    if (!args_of(ctx, in, 0, 0)) return;
    emit(ctx, SetGripper{in.word == "opengripper" ? 0.0 : 1.0}, in.s.column, display(ctx, in.s));
    return;
  }
  if (in.word == "set_speed") {
    const auto args = args_of(ctx, in, 1, 1);
    if (!args) return;
    if ((*args)[0].deferred) return (void)emit(ctx, SetSpeed{}, in.s.column, display(ctx, in.s));
    const auto v = number(ctx, (*args)[0], "a speed fraction in (0, 1]");
    if (!v) return;
    if (*v <= 0 || *v > 1)
      return error(ctx, (*args)[0].column, "found speed " + format_number(*v) + ", expected a fraction in (0, 1]");
    if (*v < kMinSpeedFraction)
      return error(ctx, (*args)[0].column,
                   "found speed " + format_number(*v) + ", expected at least " + format_number(kMinSpeedFraction) +
                       " (slower would keep the arm busy for hours)");
    emit(ctx, SetSpeed{*v}, in.s.column, display(ctx, in.s));
    return;
  }
  if (in.word == "compliant") {
    const auto args = args_of(ctx, in, 1, 1);
    if (!args) return;
    const Arg& a = (*args)[0];
    if (a.deferred) return (void)emit(ctx, SetCompliant{}, in.s.column, display(ctx, in.s));
    if (a.text != "on" && a.text != "off")
      return error(ctx, a.column, "found " + shown(a.text) + ", expected on or off");
    emit(ctx, SetCompliant{a.text == "on"}, in.s.column, display(ctx, in.s));
    return;
  }
  if (in.word == "stop") {
    if (!args_of(ctx, in, 0, 0)) return;
    emit(ctx, Stop{}, in.s.column, display(ctx, in.s));
    return;
  }
}

void Parser::move_relative(Context& ctx, const std::vector<Arg>& args, int col, std::string text) {
  const Arg& ref = args[0];
  const Arg& dir = args[1];
  const Arg& dist = args[2];
  const bool ref_ok = known_name(ctx, ref, "reference position");
  std::optional<Eigen::Vector3d> v;
  if (dir.deferred) {
    v = Eigen::Vector3d::UnitZ();
  } else if (!dir.text.empty() && dir.text.front() == '[') {
    v = vector<3>(ctx, dir, "a direction [dx, dy, dz]");
    if (v && v->norm() < 1e-9) {
      error(ctx, dir.column, "found a zero direction vector, expected a non-zero [dx, dy, dz]");
      v.reset();
    }
    if (v) v->normalize();
  } else {
    v = direction_vector(dir.text);
    if (!v) error(ctx, dir.column, "found " + shown(dir.text) + ", expected up, down, left, right, forward, back or [dx, dy, dz]");
  }
  std::optional<double> d = dist.deferred ? std::optional<double>(0.0) : number(ctx, dist, "a distance in metres");
  if (!ref_ok || !v || !d) return;
  MoveRelative m{ref.text, *d * *v};
  // With the reference's joints known, solve Eq. 8 now so an unreachable target is refused
  // before anything runs.
  if (options_.positions && !ref.deferred && !dir.deferred && !dist.deferred) {
    const NamedPosition* p = options_.positions->find(ref.text);
    if (p && p->joints) {
      Eigen::Isometry3d target = to_isometry(options_.positions->pose_of(*p));
      target.translation() += m.offset;
      const auto r = ur5::regularized_ik(target, *p->joints);
      if (!r.converged || !options_.limits.contains(r.q)) {
        error(ctx, col, "moverelative target " + format_number(*d) + " m from " + quote(ref.text) +
                            " is out of reach on the reference's IK branch, expected a reachable offset");
        return;
      }
    }
  }
  emit(ctx, std::move(m), col, std::move(text));
}

void Parser::open_if(Context& ctx, Span s) {
  const auto c = branch_condition(ctx, s, 2, "if");
  Block b;
  b.line = ctx.line;
  b.column = s.column;
  b.pending_condition = emit(ctx, JumpUnless{c.value_or(Condition{}), 0}, s.column, display(ctx, s));
  ctx.blocks.push_back(std::move(b));
}

void Parser::elif(Context& ctx, Span s) {
  if (ctx.blocks.empty()) return error(ctx, s.column, "'elif' without 'if'");
  Block& b = ctx.blocks.back();
  if (b.has_else) return error(ctx, s.column, "'elif' after 'else', expected 'end'");
  const auto c = branch_condition(ctx, s, 4, "elif");
  b.jumps_to_end.push_back(emit(ctx, Jump{0}, s.column, "elif"));
  patch(*b.pending_condition);
  b.pending_condition = emit(ctx, JumpUnless{c.value_or(Condition{}), 0}, s.column, display(ctx, s));
}

void Parser::otherwise(Context& ctx, Span s, Span rest) {
  if (rest.text != ":") return error(ctx, s.column, "found " + shown(s.text) + ", expected 'else:'");
  if (ctx.blocks.empty()) return error(ctx, s.column, "'else' without 'if'");
  Block& b = ctx.blocks.back();
  if (b.has_else) return error(ctx, s.column, "a second 'else' in one 'if', expected 'end'");
  b.jumps_to_end.push_back(emit(ctx, Jump{0}, s.column, "else:"));
  patch(*b.pending_condition);
  b.pending_condition.reset();
  b.has_else = true;
}

void Parser::close_if(Context& ctx, Span s, Span rest) {
  if (!rest.text.empty()) return error(ctx, rest.column, "found " + quote(rest.text) + " after 'end', expected the end of the line");
  if (ctx.blocks.empty()) return error(ctx, s.column, "'end' without 'if'");
  Block b = std::move(ctx.blocks.back());
  ctx.blocks.pop_back();
  if (b.pending_condition) patch(*b.pending_condition);
  for (std::size_t j : b.jumps_to_end) patch(j);
}

void Parser::patch(std::size_t index) {
  const std::size_t here = steps_.size();
  std::visit(
      [here](auto& op) {
        using T = std::decay_t<decltype(op)>;
        if constexpr (std::is_same_v<T, JumpUnless> || std::is_same_v<T, Jump>) op.target = here;
      },
      steps_[index].operation);
}

void Parser::call(Context& ctx, Span s, Span rest) {
  std::size_t n = 0;
  while (n < rest.text.size() && (is_name_char(rest.text[n]) || rest.text[n] == '{' || rest.text[n] == '}')) ++n;
  const Span name_span{rest.text.substr(0, n), rest.column};
  if (name_span.text.empty()) return error(ctx, rest.column, "found " + shown(rest.text) + ", expected call PROGRAM(key=value, ...)");
  const Span after = trim({rest.text.substr(n), rest.column + static_cast<int>(n)});
  Span inside{std::string_view(), after.column};
  if (!after.text.empty()) {
    const std::size_t close = after.text.front() == '(' ? matching_paren(after.text) : std::string_view::npos;
    if (close == std::string_view::npos || !trim({after.text.substr(close + 1), 0}).text.empty())
      return error(ctx, after.column, "found " + quote(after.text) + ", expected (key=value, ...) after the program name");
    inside = {after.text.substr(1, close - 1), after.column + 1};
  }
  const auto name = substitute(ctx, name_span);
  const auto parts = split(ctx, inside);
  if (!name || !parts) return;
  Parameters call_parameters;
  bool ok = true;
  for (const Span& p : *parts) {
    const std::size_t eq = p.text.find('=');
    const Span key = trim({p.text.substr(0, eq == std::string_view::npos ? 0 : eq), p.column});
    if (eq == std::string_view::npos || key.text.empty() || !std::all_of(key.text.begin(), key.text.end(), is_word_char)) {
      error(ctx, p.column, "found " + quote(p.text) + ", expected key=value");
      ok = false;
      continue;
    }
    const auto value = substitute(ctx, trim({p.text.substr(eq + 1), p.column + static_cast<int>(eq) + 1}));
    if (!value) {
      ok = false;
      continue;
    }
    if (!call_parameters.emplace(std::string(key.text), value->text).second) {
      error(ctx, p.column, "parameter '" + std::string(key.text) + "' given twice");
      ok = false;
    }
  }
  if (!ok || name->deferred) return;
  if (!is_name(name->text)) return error(ctx, name->column, "found " + shown(name->text) + ", expected a program name");
  if (static_cast<int>(ctx.call_stack.size()) >= options_.max_call_depth)
    return error(ctx, s.column, "calls nested deeper than " + std::to_string(options_.max_call_depth));
  const auto resolved = options_.resolver ? options_.resolver(name->text, ctx.file) : std::nullopt;
  if (!resolved)
    return error(ctx, name->column, "no program " + quote(name->text) + ", expected " + name->text + ".prog beside " + ctx.file);
  const auto& [sub_file, sub_text] = *resolved;
  if (std::find(ctx.call_stack.begin(), ctx.call_stack.end(), sub_file) != ctx.call_stack.end()) {
    std::string chain;
    for (const auto& f : ctx.call_stack) chain += std::filesystem::path(f).stem().string() + " -> ";
    return error(ctx, s.column, "recursive call: " + chain + name->text + ", expected no cycle of calls");
  }
  // The callee sees the caller's parameters overlaid with the call's own.
  std::optional<Parameters> sub_parameters;
  if (ctx.parameters) {
    sub_parameters = *ctx.parameters;
    for (auto& [k, v] : call_parameters) (*sub_parameters)[k] = v;
  }
  const std::string shown_text = display(ctx, s);
  emit(ctx, EnterCall{name->text}, s.column, shown_text);
  const std::size_t before = diagnostics_.size();
  ctx.call_stack.push_back(sub_file);
  parse(sub_text, sub_file, name->text, sub_parameters ? &*sub_parameters : nullptr, ctx.call_stack);
  ctx.call_stack.pop_back();
  if (diagnostics_.size() > before)
    error(ctx, name->column, "in the program " + quote(name->text) + " called here (" +
                                 std::to_string(diagnostics_.size() - before) + " error(s) above)");
  emit(ctx, ExitCall{}, s.column, shown_text);
}

}  // namespace aura::action::detail
