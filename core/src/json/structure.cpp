#include "aura/json/structure.hpp"

#include <unordered_map>

#include <nlohmann/json.hpp>

#include "aura/json/pointer.hpp"

namespace aura::json {

namespace {

struct Position {
  int line = 1;
  int column = 1;
};

// One open object or array on the scan's own stack (never the C++ call stack).
struct Frame {
  bool object = false;
  bool expect_key = false;          // objects: the next string is a key
  std::size_t index = 0;            // arrays: the current element
  std::string key;                  // objects: the current member
  std::unordered_map<std::string, Position> keys;
};

std::string pointer_of(const std::vector<Frame>& stack) {
  std::string out;
  for (const auto& frame : stack) {
    if (frame.object) {
      if (!frame.expect_key || !frame.key.empty()) out += '/' + pointer_token(frame.key);
    } else {
      out += '/' + std::to_string(frame.index);
    }
  }
  return out;
}

// A key as the parser will see it: escapes decoded when there are any.
std::string decode_key(std::string_view token) {
  if (token.find('\\') == std::string_view::npos) return std::string(token.substr(1, token.size() - 2));
  const nlohmann::json decoded = nlohmann::json::parse(token.begin(), token.end(), nullptr, false);
  return decoded.is_string() ? decoded.get<std::string>() : std::string(token);
}

// A key shown in a message: at most 80 bytes of it.
std::string shown(const std::string& key) {
  return key.size() <= 80 ? key : key.substr(0, 80) + "...";
}

class Scanner {
 public:
  Scanner(std::string_view text, const std::string& file, const ParseLimits& limits)
      : text_(text), file_(file), limits_(limits) {}

  std::vector<Diagnostic> run() {
    if (text_.size() > limits_.max_bytes) {
      fail({}, "the text is " + std::to_string(text_.size()) + " bytes, more than the limit of " +
                   std::to_string(limits_.max_bytes) + " bytes");
      return std::move(out_);
    }
    if (const auto nul = text_.find('\0'); nul != std::string_view::npos) {
      while (i_ < nul) advance();
      fail({}, "a NUL byte, expected JSON text (the parser would stop reading there and ignore the rest)");
      return std::move(out_);
    }
    while (i_ < text_.size() && !stopped_) step();
    if (duplicates_ > kMaxReportedDuplicates)
      out_.push_back({file_, "", 0, 0,
                      "... and " + std::to_string(duplicates_ - kMaxReportedDuplicates) + " more duplicate keys"});
    return std::move(out_);
  }

 private:
  Position here() const { return {line_, static_cast<int>(i_ - line_start_) + 1}; }

  void fail(const std::string& pointer, std::string message) {
    const Position at = here();
    out_.push_back({file_, pointer, at.line, at.column, std::move(message)});
    stopped_ = true;
  }

  void advance() {
    if (text_[i_] == '\n') {
      ++line_;
      line_start_ = i_ + 1;
    }
    ++i_;
  }

  void count_value() {
    if (++elements_ > limits_.max_elements)
      fail(pointer_of(stack_), "more than " + std::to_string(limits_.max_elements) + " values in one document (the limit)");
  }

  void step() {
    const char c = text_[i_];
    switch (c) {
      case '{':
      case '[': open(c == '{'); return;
      case '}':
      case ']':
        if (!stack_.empty()) stack_.pop_back();
        advance();
        return;
      case ',':
        if (!stack_.empty()) {
          if (stack_.back().object) stack_.back().expect_key = true;
          else ++stack_.back().index;
        }
        advance();
        return;
      case '"': string(); return;
      case ':': case ' ': case '\t': case '\r': case '\n': advance(); return;
      default: literal(); return;
    }
  }

  void open(bool object) {
    count_value();
    if (stopped_) return;
    if (stack_.size() >= limits_.max_depth) {
      fail(pointer_of(stack_), "nested deeper than " + std::to_string(limits_.max_depth) + " levels (the limit)");
      return;
    }
    Frame frame;
    frame.object = object;
    frame.expect_key = object;
    stack_.push_back(std::move(frame));
    advance();
  }

  void string() {
    const Position start = here();
    const std::size_t begin = i_;
    advance();
    while (i_ < text_.size() && text_[i_] != '"') {
      if (text_[i_] == '\\' && i_ + 1 < text_.size()) advance();
      advance();
    }
    if (i_ >= text_.size()) {  // unterminated: the parser says where
      stopped_ = true;
      return;
    }
    advance();
    const std::string_view token = text_.substr(begin, i_ - begin);
    if (!stack_.empty() && stack_.back().object && stack_.back().expect_key) key(decode_key(token), start);
    else count_value();
  }

  void key(std::string name, Position at) {
    Frame& frame = stack_.back();
    frame.expect_key = false;
    frame.key = name;
    const auto [first, inserted] = frame.keys.emplace(name, at);
    if (inserted) return;
    if (++duplicates_ > kMaxReportedDuplicates) return;
    out_.push_back({file_, pointer_of(stack_), at.line, at.column,
                    "duplicate key \"" + shown(name) + "\" (first at line " + std::to_string(first->second.line) +
                        ", column " + std::to_string(first->second.column) +
                        "), expected each key once in an object (the first would be silently replaced)"});
  }

  void literal() {
    count_value();
    while (i_ < text_.size()) {
      const char c = text_[i_];
      if (c == ',' || c == '}' || c == ']' || c == ':' || c == '"' || c == '{' || c == '[' || c == ' ' || c == '\t' ||
          c == '\r' || c == '\n')
        break;
      advance();
    }
  }

  std::string_view text_;
  const std::string& file_;
  const ParseLimits& limits_;
  std::vector<Frame> stack_;
  std::vector<Diagnostic> out_;
  std::size_t i_ = 0;
  std::size_t line_start_ = 0;
  int line_ = 1;
  std::size_t elements_ = 0;
  std::size_t duplicates_ = 0;
  bool stopped_ = false;
};

}  // namespace

std::vector<Diagnostic> check_structure(std::string_view text, const std::string& file, const ParseLimits& limits) {
  return Scanner(text, file, limits).run();
}

}  // namespace aura::json
