#include "aura/action/program.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

namespace aura::action {

namespace {

using Parameters = std::map<std::string, std::string>;

constexpr double kUnitTolerance = 1e-3;

constexpr const char* kInstructionList =
    "movetojoint, movetopose, movej, movel, moverelative, wait, gripper, opengripper, "
    "closegripper, set_speed, compliant, if, elif, else, end, call, stop";

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }
bool is_word_char(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
}
bool is_name_char(char c) { return is_word_char(c) || c == '-' || c == '.'; }

// A piece of the line with the 1-based column of its first character.
struct Span {
  std::string_view text;
  int column = 1;
};

Span trim(Span s) {
  std::size_t b = 0, e = s.text.size();
  while (b < e && is_space(s.text[b])) ++b;
  while (e > b && is_space(s.text[e - 1])) --e;
  return {s.text.substr(b, e - b), s.column + static_cast<int>(b)};
}

std::string quote(std::string_view s) {
  std::string r = "'";
  r.append(s.size() > 60 ? std::string(s.substr(0, 57)) + "..." : std::string(s));
  r += "'";
  return r;
}

std::string shown(std::string_view s) { return s.empty() ? std::string("nothing") : quote(s); }

std::string format_number(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}

bool is_name(std::string_view s) {
  if (s.empty()) return false;
  return std::all_of(s.begin(), s.end(), is_name_char);
}

class Parser {
 public:
  Parser(const ParseOptions& options, std::vector<Diagnostic>& diagnostics, std::vector<Step>& steps)
      : options_(options), diagnostics_(diagnostics), steps_(steps) {}

  // Parses one program (the top one or an inlined sub-program) into steps_.
  void parse(std::string_view text, const std::string& file, const std::string& program,
             const Parameters* parameters, std::vector<std::string>& call_stack) {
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

 private:
  struct Block {
    int line = 0, column = 0;
    std::optional<std::size_t> pending_condition;  // JumpUnless to patch at next branch
    std::vector<std::size_t> jumps_to_end;
    bool has_else = false;
  };
  struct Context {
    const std::string& file;
    const std::string& program;
    const Parameters* parameters;  // nullptr = template check
    std::vector<std::string>& call_stack;
    std::vector<Block> blocks;
    int line;
  };
  // An argument after {key} substitution; `deferred` when it holds unresolved tokens.
  struct Arg {
    std::string text;
    int column = 1;
    bool deferred = false;
  };

  void error(const Context& ctx, int line, int column, std::string message) {
    diagnostics_.push_back(Diagnostic{ctx.file, "", line, column, std::move(message)});
  }
  void error(const Context& ctx, int column, std::string message) {
    error(ctx, ctx.line, column, std::move(message));
  }

  std::size_t emit(const Context& ctx, Operation op, int column, std::string text) {
    steps_.push_back(Step{std::move(op), ctx.program, ctx.file, ctx.line, column, std::move(text)});
    return steps_.size() - 1;
  }

  // Replaces {key} tokens. Returns nullopt after reporting a missing parameter or a bad token.
  std::optional<Arg> substitute(const Context& ctx, Span s) {
    Arg out{std::string(), s.column, false};
    if (s.text.find_first_of("{}") == std::string_view::npos) {
      out.text.assign(s.text);
      return out;
    }
    out.text.reserve(s.text.size());
    bool ok = true;
    for (std::size_t i = 0; i < s.text.size(); ++i) {
      const char c = s.text[i];
      if (c == '}') {
        error(ctx, s.column + static_cast<int>(i), "found '}' without '{', expected a {key} token");
        return std::nullopt;
      }
      if (c != '{') {
        out.text += c;
        continue;
      }
      const std::size_t close = s.text.find('}', i);
      if (close == std::string_view::npos) {
        error(ctx, s.column + static_cast<int>(i), "found an unclosed '{', expected {key}");
        return std::nullopt;
      }
      const std::string_view key = s.text.substr(i + 1, close - i - 1);
      if (key.empty() || !std::all_of(key.begin(), key.end(), is_word_char)) {
        error(ctx, s.column + static_cast<int>(i),
              "found token " + quote(s.text.substr(i, close - i + 1)) +
                  ", expected {key} with a key of letters, digits and '_'");
        return std::nullopt;
      }
      if (!ctx.parameters) {
        out.deferred = true;
        out.text.append(s.text.substr(i, close - i + 1));
      } else {
        const auto it = ctx.parameters->find(std::string(key));
        if (it == ctx.parameters->end()) {
          std::string given;
          for (const auto& [k, _] : *ctx.parameters) given += (given.empty() ? "" : ", ") + k;
          error(ctx, s.column + static_cast<int>(i),
                "missing parameter '" + std::string(key) + "' for token {" + std::string(key) +
                    "} (given: " + (given.empty() ? std::string("none") : given) + ")");
          ok = false;
        } else {
          out.text += it->second;
        }
      }
      i = close;
    }
    if (!ok) return std::nullopt;
    return out;
  }

  // Splits "a, [b, c], d" at top-level commas.
  std::optional<std::vector<Span>> split(const Context& ctx, Span inside) {
    std::vector<Span> parts;
    const Span whole = trim(inside);
    if (whole.text.empty()) return parts;
    int depth = 0;
    std::size_t start = 0;
    const std::string_view t = inside.text;
    for (std::size_t i = 0; i <= t.size(); ++i) {
      const char c = i < t.size() ? t[i] : ',';
      if (c == '[' || c == '(') ++depth;
      if (c == ']' || c == ')') {
        if (--depth < 0) {
          error(ctx, inside.column + static_cast<int>(i), std::string("found an unmatched '") + c + "'");
          return std::nullopt;
        }
      }
      if (c == ',' && (depth == 0 || i == t.size())) {
        const Span part = trim({t.substr(start, i - start), inside.column + static_cast<int>(start)});
        if (part.text.empty()) {
          error(ctx, part.column, "found an empty argument, expected a value between commas");
          return std::nullopt;
        }
        parts.push_back(part);
        start = i + 1;
      }
    }
    if (depth != 0) {
      error(ctx, inside.column, "found an unclosed '[', expected ']'");
      return std::nullopt;
    }
    return parts;
  }

  std::optional<double> number(const Context& ctx, const Arg& a, const char* what) {
    std::string_view t = a.text;
    while (!t.empty() && is_space(t.front())) t.remove_prefix(1);
    while (!t.empty() && is_space(t.back())) t.remove_suffix(1);
    std::string_view digits = t;
    if (!digits.empty() && digits.front() == '+') digits.remove_prefix(1);
    double v = 0.0;
    const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), v);
    if (digits.empty() || ec != std::errc() || end != digits.data() + digits.size() || !std::isfinite(v)) {
      error(ctx, a.column, "found " + shown(t) + ", expected " + what);
      return std::nullopt;
    }
    return v;
  }

  // "[a, b, ...]" with exactly n numbers.
  template <int N>
  std::optional<Eigen::Matrix<double, N, 1>> vector(const Context& ctx, const Arg& a, const char* what) {
    const Span s = trim({a.text, a.column});
    if (s.text.size() < 2 || s.text.front() != '[' || s.text.back() != ']') {
      error(ctx, a.column, "found " + shown(s.text) + ", expected " + what);
      return std::nullopt;
    }
    const auto parts = split(ctx, {s.text.substr(1, s.text.size() - 2), s.column + 1});
    if (!parts) return std::nullopt;
    if (parts->size() != static_cast<std::size_t>(N)) {
      error(ctx, a.column, "found " + std::to_string(parts->size()) + " numbers, expected " + what);
      return std::nullopt;
    }
    Eigen::Matrix<double, N, 1> r;
    for (int i = 0; i < N; ++i) {
      const Span& p = (*parts)[static_cast<std::size_t>(i)];
      const auto v = number(ctx, Arg{std::string(p.text), p.column, false}, "a number");
      if (!v) return std::nullopt;
      r[i] = *v;
    }
    return r;
  }

  // Parses and substitutes every argument; checks the count.
  std::optional<std::vector<Arg>> arguments(const Context& ctx, std::string_view name, Span inside,
                                            std::size_t min, std::size_t max, int name_column) {
    const auto parts = split(ctx, inside);
    if (!parts) return std::nullopt;
    if (parts->size() < min || parts->size() > max) {
      std::string expected = min == max ? std::to_string(min) : std::to_string(min) + " to " + std::to_string(max);
      error(ctx, name_column,
            std::string(name) + " takes " + expected + " argument" + (max == 1 ? "" : "s") + ", found " +
                std::to_string(parts->size()));
      return std::nullopt;
    }
    std::vector<Arg> args;
    args.reserve(parts->size());
    bool ok = true;
    for (const Span& p : *parts) {
      auto a = substitute(ctx, p);
      if (!a) {
        ok = false;
        continue;
      }
      args.push_back(std::move(*a));
    }
    if (!ok) return std::nullopt;
    return args;
  }

  bool known_name(const Context& ctx, const Arg& a, const char* role) {
    if (!is_name(a.text)) {
      if (a.deferred) return true;
      error(ctx, a.column, "found " + shown(a.text) + ", expected the name of a " + role);
      return false;
    }
    if (options_.positions && !options_.positions->contains(a.text)) {
      error(ctx, a.column, "unknown named position " + quote(a.text) + ", expected one of named_positions.json");
      return false;
    }
    return true;
  }

  std::optional<Joints> joints(const Context& ctx, const Arg& a) {
    if (a.deferred) return Joints::Zero();
    auto q = vector<6>(ctx, a, "a list of 6 joint angles [j1, j2, j3, j4, j5, j6] in radians");
    if (!q) return std::nullopt;
    if (!options_.limits.contains(*q)) {
      error(ctx, a.column, "joint target outside the joint limits, expected each angle in [-2*pi, 2*pi]");
      return std::nullopt;
    }
    return q;
  }

  std::optional<Pose> pose(const Context& ctx, const Arg& position, const Arg& orientation) {
    if (position.deferred || orientation.deferred) return Pose{};
    const auto p = vector<3>(ctx, position, "a position [x, y, z] in metres");
    const auto q = vector<4>(ctx, orientation, "a unit quaternion [qw, qx, qy, qz]");
    if (!p || !q) return std::nullopt;
    const double norm = q->norm();
    if (std::abs(norm - 1.0) > kUnitTolerance) {
      error(ctx, orientation.column,
            "found a quaternion of norm " + format_number(norm) + ", expected a unit quaternion (tolerance 1e-3)");
      return std::nullopt;
    }
    Pose r;
    r.position = *p;
    r.orientation = Eigen::Quaterniond((*q)[0], (*q)[1], (*q)[2], (*q)[3]).normalized();
    if (ur5::analytic_ik(to_isometry(r)).count == 0) {
      error(ctx, position.column, "pose is out of the UR5's reach, expected a reachable pose");
      return std::nullopt;
    }
    return r;
  }

  std::optional<Condition> condition(const Context& ctx, Span s) {
    s = trim(s);
    Condition c;
    std::size_t n = 0;
    while (n < s.text.size() && is_word_char(s.text[n])) ++n;
    const std::string_view word = s.text.substr(0, n);
    const Span rest = trim({s.text.substr(n), s.column + static_cast<int>(n)});
    if (word == "not" && !rest.text.empty() && rest.text.front() != '(') {
      auto inner = condition(ctx, rest);
      if (!inner) return std::nullopt;
      inner->negated = !inner->negated;
      return inner;
    }
    if (word == "gripper_closed" || word == "gripper_open") {
      if (!rest.text.empty()) {
        error(ctx, rest.column, "found " + quote(rest.text) + " after " + std::string(word) + ", expected ':'");
        return std::nullopt;
      }
      c.kind = word == "gripper_closed" ? Condition::Kind::gripper_closed : Condition::Kind::gripper_open;
      return c;
    }
    if (word == "near") {
      if (rest.text.size() < 2 || rest.text.front() != '(' || rest.text.back() != ')') {
        error(ctx, rest.column, "found " + shown(rest.text) + ", expected near(NAME) or near(NAME, tol_rad)");
        return std::nullopt;
      }
      const auto args = arguments(ctx, "near", {rest.text.substr(1, rest.text.size() - 2), rest.column + 1}, 1, 2, s.column);
      if (!args) return std::nullopt;
      if (!known_name(ctx, (*args)[0], "position")) return std::nullopt;
      c.kind = Condition::Kind::near;
      c.name = (*args)[0].text;
      if (args->size() == 2 && !(*args)[1].deferred) {
        const auto tol = number(ctx, (*args)[1], "a tolerance in radians");
        if (!tol) return std::nullopt;
        if (*tol <= 0) {
          error(ctx, (*args)[1].column, "found tolerance " + format_number(*tol) + ", expected a value > 0");
          return std::nullopt;
        }
        c.tolerance = *tol;
      }
      return c;
    }
    error(ctx, s.column, "found condition " + shown(s.text) +
                             ", expected gripper_closed, gripper_open, near(NAME[, tol_rad]) or not COND");
    return std::nullopt;
  }

  // `if COND:` / `elif COND:`; `keyword_length` characters of s are the keyword.
  std::optional<Condition> branch_condition(const Context& ctx, Span s, std::size_t keyword_length,
                                            std::string_view keyword) {
    Span rest = trim({s.text.substr(keyword_length), s.column + static_cast<int>(keyword_length)});
    if (rest.text.empty() || rest.text.back() != ':') {
      error(ctx, s.column, std::string(keyword) + " needs a condition and a ':' at the end of the line");
      return std::nullopt;
    }
    rest.text.remove_suffix(1);
    rest = trim(rest);
    if (rest.text.empty()) {
      error(ctx, s.column, std::string(keyword) + " needs a condition before ':'");
      return std::nullopt;
    }
    const auto sub = substitute(ctx, rest);
    if (!sub) return std::nullopt;
    if (sub->deferred) return Condition{};
    // Parse the substituted text; columns refer to the original line.
    const std::string text = sub->text;
    return condition(ctx, {text, rest.column});
  }

  std::string display(const Context& ctx, Span s) {
    if (!ctx.parameters || s.text.find('{') == std::string_view::npos) return std::string(s.text);
    std::string out;
    for (std::size_t i = 0; i < s.text.size(); ++i) {
      const std::size_t close = s.text[i] == '{' ? s.text.find('}', i) : std::string_view::npos;
      if (close != std::string_view::npos) {
        const auto it = ctx.parameters->find(std::string(s.text.substr(i + 1, close - i - 1)));
        if (it != ctx.parameters->end()) {
          out += it->second;
          i = close;
          continue;
        }
      }
      out += s.text[i];
    }
    return out;
  }

  void statement(Context& ctx, Span s) {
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

  static std::size_t matching_paren(std::string_view t) {
    int depth = 0;
    for (std::size_t i = 0; i < t.size(); ++i) {
      if (t[i] == '(') ++depth;
      if (t[i] == ')' && --depth == 0) return i;
    }
    return std::string_view::npos;
  }

  void instruction(Context& ctx, Span s, std::string_view word, Span inside, bool has_parens) {
    const int col = s.column;
    auto args_of = [&](std::size_t min, std::size_t max) -> std::optional<std::vector<Arg>> {
      if (!has_parens && min > 0) {
        error(ctx, col, std::string(word) + " needs arguments in parentheses");
        return std::nullopt;
      }
      return arguments(ctx, word, inside, min, max, col);
    };
    auto text = [&] { return display(ctx, s); };

    if (word == "movetojoint" || word == "movej") {
      const auto args = args_of(1, 1);
      if (!args) return;
      const Arg& a = (*args)[0];
      if (word == "movej" && !a.text.empty() && a.text.front() != '[') {
        if (known_name(ctx, a, "joint position")) emit(ctx, MoveNamedJoints{a.text}, col, text());
        return;
      }
      if (const auto q = joints(ctx, a)) emit(ctx, MoveJoints{*q}, col, text());
      return;
    }
    if (word == "movetopose" || word == "movel") {
      if (word == "movel" && has_parens) {
        const auto parts = split(ctx, inside);
        if (!parts) return;
        if (parts->size() == 1 && !(*parts)[0].text.empty() && (*parts)[0].text.front() == '[')
          return error(ctx, col, "movel takes a position name or 2 arguments ([x, y, z], [qw, qx, qy, qz]), found 1");
        if (parts->size() == 1) {
          const auto args = args_of(1, 1);
          if (!args) return;
          if (known_name(ctx, (*args)[0], "Cartesian position")) emit(ctx, MoveNamedPose{(*args)[0].text}, col, text());
          return;
        }
      }
      const auto args = args_of(2, 2);
      if (!args) return;
      if (const auto p = pose(ctx, (*args)[0], (*args)[1])) emit(ctx, MovePose{*p}, col, text());
      return;
    }
    if (word == "moverelative") {
      const auto args = args_of(3, 3);
      if (!args) return;
      return move_relative(ctx, *args, col, text());
    }
    if (word == "wait") {
      const auto args = args_of(1, 1);
      if (!args) return;
      if ((*args)[0].deferred) return (void)emit(ctx, Wait{}, col, text());
      const auto v = number(ctx, (*args)[0], "a duration in seconds");
      if (!v) return;
      if (*v < 0) return error(ctx, (*args)[0].column, "found " + format_number(*v) + " s, expected a duration >= 0");
      emit(ctx, Wait{*v}, col, text());
      return;
    }
    if (word == "gripper") {
      const auto args = args_of(1, 1);
      if (!args) return;
      if ((*args)[0].deferred) return (void)emit(ctx, SetGripper{}, col, text());
      const auto v = number(ctx, (*args)[0], "a gripper closure in [0, 1]");
      if (!v) return;
      if (*v < 0 || *v > 1)
        return error(ctx, (*args)[0].column,
                     "found gripper value " + format_number(*v) + ", expected a closure in [0, 1] (0 open, 1 closed)");
      emit(ctx, SetGripper{*v}, col, text());
      return;
    }
    if (word == "opengripper" || word == "closegripper") {
      if (!args_of(0, 0)) return;
      emit(ctx, SetGripper{word == "opengripper" ? 0.0 : 1.0}, col, text());
      return;
    }
    if (word == "set_speed") {
      const auto args = args_of(1, 1);
      if (!args) return;
      if ((*args)[0].deferred) return (void)emit(ctx, SetSpeed{}, col, text());
      const auto v = number(ctx, (*args)[0], "a speed fraction in (0, 1]");
      if (!v) return;
      if (*v <= 0 || *v > 1)
        return error(ctx, (*args)[0].column, "found speed " + format_number(*v) + ", expected a fraction in (0, 1]");
      emit(ctx, SetSpeed{*v}, col, text());
      return;
    }
    if (word == "compliant") {
      const auto args = args_of(1, 1);
      if (!args) return;
      const Arg& a = (*args)[0];
      if (a.deferred) return (void)emit(ctx, SetCompliant{}, col, text());
      if (a.text != "on" && a.text != "off")
        return error(ctx, a.column, "found " + shown(a.text) + ", expected on or off");
      emit(ctx, SetCompliant{a.text == "on"}, col, text());
      return;
    }
    if (word == "stop") {
      if (!args_of(0, 0)) return;
      emit(ctx, Stop{}, col, text());
      return;
    }
    error(ctx, col, "unknown instruction " + quote(word) + ", expected one of " + kInstructionList);
  }

  void move_relative(Context& ctx, const std::vector<Arg>& args, int col, std::string text) {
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

  void open_if(Context& ctx, Span s) {
    const auto c = branch_condition(ctx, s, 2, "if");
    Block b;
    b.line = ctx.line;
    b.column = s.column;
    b.pending_condition = emit(ctx, JumpUnless{c.value_or(Condition{}), 0}, s.column, display(ctx, s));
    ctx.blocks.push_back(std::move(b));
  }

  void elif(Context& ctx, Span s) {
    if (ctx.blocks.empty()) return error(ctx, s.column, "'elif' without 'if'");
    Block& b = ctx.blocks.back();
    if (b.has_else) return error(ctx, s.column, "'elif' after 'else', expected 'end'");
    const auto c = branch_condition(ctx, s, 4, "elif");
    b.jumps_to_end.push_back(emit(ctx, Jump{0}, s.column, "elif"));
    patch(*b.pending_condition);
    b.pending_condition = emit(ctx, JumpUnless{c.value_or(Condition{}), 0}, s.column, display(ctx, s));
  }

  void otherwise(Context& ctx, Span s, Span rest) {
    if (rest.text != ":") return error(ctx, s.column, "found " + shown(s.text) + ", expected 'else:'");
    if (ctx.blocks.empty()) return error(ctx, s.column, "'else' without 'if'");
    Block& b = ctx.blocks.back();
    if (b.has_else) return error(ctx, s.column, "a second 'else' in one 'if', expected 'end'");
    b.jumps_to_end.push_back(emit(ctx, Jump{0}, s.column, "else:"));
    patch(*b.pending_condition);
    b.pending_condition.reset();
    b.has_else = true;
  }

  void close_if(Context& ctx, Span s, Span rest) {
    if (!rest.text.empty()) return error(ctx, rest.column, "found " + quote(rest.text) + " after 'end', expected the end of the line");
    if (ctx.blocks.empty()) return error(ctx, s.column, "'end' without 'if'");
    Block b = std::move(ctx.blocks.back());
    ctx.blocks.pop_back();
    if (b.pending_condition) patch(*b.pending_condition);
    for (std::size_t j : b.jumps_to_end) patch(j);
  }

  // Points the jump at `index` to the next step to be emitted.
  void patch(std::size_t index) {
    const std::size_t here = steps_.size();
    std::visit(
        [here](auto& op) {
          using T = std::decay_t<decltype(op)>;
          if constexpr (std::is_same_v<T, JumpUnless> || std::is_same_v<T, Jump>) op.target = here;
        },
        steps_[index].operation);
  }

  void call(Context& ctx, Span s, Span rest) {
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

  const ParseOptions& options_;
  std::vector<Diagnostic>& diagnostics_;
  std::vector<Step>& steps_;
};

std::string read_text(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open " + file.string());
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

std::optional<Eigen::Vector3d> direction_vector(std::string_view word) {
  if (word == "up") return Eigen::Vector3d::UnitZ();
  if (word == "down") return -Eigen::Vector3d::UnitZ();
  if (word == "forward") return Eigen::Vector3d::UnitX();
  if (word == "back") return -Eigen::Vector3d::UnitX();
  if (word == "left") return Eigen::Vector3d::UnitY();
  if (word == "right") return -Eigen::Vector3d::UnitY();
  return std::nullopt;
}

ProgramResolver sibling_file_resolver() {
  return [](const std::string& name, const std::string& caller_file)
             -> std::optional<std::pair<std::string, std::string>> {
    const std::filesystem::path file = std::filesystem::path(caller_file).parent_path() / (name + ".prog");
    std::error_code ec;
    if (!std::filesystem::is_regular_file(file, ec)) return std::nullopt;
    try {
      return std::make_pair(file.lexically_normal().string(), read_text(file));
    } catch (const std::exception&) {
      return std::nullopt;
    }
  };
}

ParseResult parse_program(std::string_view text, const std::string& file, const ParseOptions& options) {
  ParseResult result;
  Program program;
  program.file = file;
  program.name = std::filesystem::path(file).stem().string();
  program.steps.reserve(static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')) + 1);
  Parser parser(options, result.diagnostics, program.steps);
  std::vector<std::string> call_stack{std::filesystem::path(file).lexically_normal().string()};
  parser.parse(text, file, program.name, options.parameters ? &*options.parameters : nullptr, call_stack);
  if (result.diagnostics.empty()) result.program = std::move(program);
  return result;
}

ParseResult load_program(const std::filesystem::path& file, const ParseOptions& options) {
  std::string text;
  try {
    text = read_text(file);
  } catch (const std::exception&) {
    ParseResult r;
    r.diagnostics.push_back(Diagnostic{file.string(), "", 0, 0, "cannot open the program file"});
    return r;
  }
  return parse_program(text, file.string(), options);
}

std::map<std::string, std::string> parameters_from_json(const nlohmann::json& parameters) {
  std::map<std::string, std::string> out;
  if (!parameters.is_object()) return out;
  for (const auto& [key, value] : parameters.items())
    out[key] = value.is_string() ? value.get<std::string>() : value.dump();
  return out;
}

}  // namespace aura::action
