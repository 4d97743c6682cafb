// The .prog parser's pieces below a statement: text helpers, {key} substitution, and the
// readers of arguments, positions, poses and conditions (program_parser.hpp).
#include "aura/json/text_file.hpp"
#include "program_parser.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <sstream>

namespace aura::action::detail {

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }
bool is_word_char(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
}
bool is_name_char(char c) { return is_word_char(c) || c == '-' || c == '.'; }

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

std::string read_text(const std::filesystem::path& file) { return aura::json::read_text_file_or_throw(file, kMaxProgramBytes); }

void Parser::error(const Context& ctx, int line, int column, std::string message) {
  diagnostics_.push_back(Diagnostic{ctx.file, "", line, column, std::move(message)});
}

void Parser::error(const Context& ctx, int column, std::string message) {
  error(ctx, ctx.line, column, std::move(message));
}

std::size_t Parser::emit(const Context& ctx, Operation op, int column, std::string text) {
  steps_.push_back(Step{std::move(op), ctx.program, ctx.file, ctx.line, column, std::move(text)});
  return steps_.size() - 1;
}

std::optional<Parser::Arg> Parser::substitute(const Context& ctx, Span s) {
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

std::optional<std::vector<Span>> Parser::split(const Context& ctx, Span inside) {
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

std::optional<double> Parser::number(const Context& ctx, const Arg& a, const char* what) {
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

template <int N>
std::optional<Eigen::Matrix<double, N, 1>> Parser::vector(const Context& ctx, const Arg& a, const char* what) {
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

std::optional<std::vector<Parser::Arg>> Parser::arguments(const Context& ctx, std::string_view name, Span inside, std::size_t min, std::size_t max, int name_column) {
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

bool Parser::known_name(const Context& ctx, const Arg& a, const char* role) {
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

std::optional<Joints> Parser::joints(const Context& ctx, const Arg& a) {
  if (a.deferred) return Joints::Zero();
  auto q = vector<6>(ctx, a, "a list of 6 joint angles [j1, j2, j3, j4, j5, j6] in radians");
  if (!q) return std::nullopt;
  if (!options_.limits.contains(*q)) {
    error(ctx, a.column, "joint target outside the joint limits, expected each angle in [-2*pi, 2*pi]");
    return std::nullopt;
  }
  return q;
}

std::optional<Pose> Parser::pose(const Context& ctx, const Arg& position, const Arg& orientation) {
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

std::optional<Condition> Parser::condition(const Context& ctx, Span s) {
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

std::optional<Condition> Parser::branch_condition(const Context& ctx, Span s, std::size_t keyword_length, std::string_view keyword) {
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

std::string Parser::display(const Context& ctx, Span s) {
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

}  // namespace aura::action::detail
