// Internal to aura_action: the .prog parser (aura/action/program.hpp has the language).
// A Parser reads one program line by line into Steps, inlining called sub-programs and
// patching the jumps of if/elif/else/end; every mistake becomes a Diagnostic with the
// line and column, and parsing goes on so that one run reports them all.
// program_args.cpp has the argument readers, program_statements.cpp the statements.
#pragma once

#include <cstddef>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "aura/action/program.hpp"

namespace aura::action::detail {

using Parameters = std::map<std::string, std::string>;

inline constexpr double kUnitTolerance = 1e-3;

inline constexpr const char* kInstructionList =
    "movetojoint, movetopose, movej, movel, moverelative, wait, gripper, opengripper, "
    "closegripper, set_speed, compliant, if, elif, else, end, call, stop";

bool is_space(char c);
bool is_word_char(char c);
bool is_name_char(char c);

// A piece of the line with the 1-based column of its first character.
struct Span {
  std::string_view text;
  int column = 1;
};

Span trim(Span s);
std::string quote(std::string_view s);   // 'text', long texts cut with ...
std::string shown(std::string_view s);   // quote(s), or "nothing"
std::string format_number(double v);
bool is_name(std::string_view s);        // a position or program name
// A program file is at most 1 MiB (a long hand-written program is a few kB; a 1,000,000-line
// one stalled a cycle for 7 s). Throws DiagnosticError naming what the path is otherwise.
inline constexpr std::size_t kMaxProgramBytes = std::size_t{1} << 20;
std::string read_text(const std::filesystem::path& file);

class Parser {
 public:
  Parser(const ParseOptions& options, std::vector<Diagnostic>& diagnostics, std::vector<Step>& steps)
      : options_(options), diagnostics_(diagnostics), steps_(steps) {}

  // Parses one program (the top one or an inlined sub-program) into steps_.
  void parse(std::string_view text, const std::string& file, const std::string& program, const Parameters* parameters, std::vector<std::string>& call_stack);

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

  void error(const Context& ctx, int line, int column, std::string message);
  void error(const Context& ctx, int column, std::string message);

  std::size_t emit(const Context& ctx, Operation op, int column, std::string text);

  // Replaces {key} tokens. Returns nullopt after reporting a missing parameter or a bad token.
  std::optional<Arg> substitute(const Context& ctx, Span s);

  // Splits "a, [b, c], d" at top-level commas.
  std::optional<std::vector<Span>> split(const Context& ctx, Span inside);

  std::optional<double> number(const Context& ctx, const Arg& a, const char* what);

  // "[a, b, ...]" with exactly n numbers.
  template <int N>
  std::optional<Eigen::Matrix<double, N, 1>> vector(const Context& ctx, const Arg& a, const char* what);

  // Parses and substitutes every argument; checks the count.
  std::optional<std::vector<Arg>> arguments(const Context& ctx, std::string_view name, Span inside, std::size_t min, std::size_t max, int name_column);

  bool known_name(const Context& ctx, const Arg& a, const char* role);

  std::optional<Joints> joints(const Context& ctx, const Arg& a);

  std::optional<Pose> pose(const Context& ctx, const Arg& position, const Arg& orientation);

  std::optional<Condition> condition(const Context& ctx, Span s);

  // `if COND:` / `elif COND:`; `keyword_length` characters of s are the keyword.
  std::optional<Condition> branch_condition(const Context& ctx, Span s, std::size_t keyword_length, std::string_view keyword);

  std::string display(const Context& ctx, Span s);

  void statement(Context& ctx, Span s);

  static std::size_t matching_paren(std::string_view t);

  // One instruction: `word` and, with parentheses, the text between them.
  struct Invocation {
    Span s;
    std::string_view word;
    Span inside;
    bool has_parens = false;
  };
  void instruction(Context& ctx, Span s, std::string_view word, Span inside, bool has_parens);
  // Its arguments, between min and max of them (reported when there are no parentheses).
  std::optional<std::vector<Arg>> args_of(const Context& ctx, const Invocation& in, std::size_t min, std::size_t max);
  void motion(Context& ctx, const Invocation& in);   // movej, movel, moverelative, ...
  void setting(Context& ctx, const Invocation& in);  // wait, gripper, set_speed, compliant, stop

  void move_relative(Context& ctx, const std::vector<Arg>& args, int col, std::string text);
  // movej's optional second argument `plan=true|false`; false after reporting a mistake.
  bool plan_argument(const Context& ctx, const Arg& a, std::optional<bool>& plan);

  void open_if(Context& ctx, Span s);

  void elif(Context& ctx, Span s);

  void otherwise(Context& ctx, Span s, Span rest);

  void close_if(Context& ctx, Span s, Span rest);

  // Points the jump at `index` to the next step to be emitted.
  void patch(std::size_t index);

  void call(Context& ctx, Span s, Span rest);

  const ParseOptions& options_;
  std::vector<Diagnostic>& diagnostics_;
  std::vector<Step>& steps_;
};

}  // namespace aura::action::detail
