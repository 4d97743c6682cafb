// The condition language's tokenizer (expression_lexer.hpp): hand-written, one pass, no
// regular expressions (conditions come from task files and need not be trusted).
#include "expression_lexer.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cstdio>

namespace aura::task::detail {

namespace {

bool is_name_start(char c) { return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || c == '_'; }
bool is_name_char(char c) { return is_name_start(c) || (c >= '0' && c <= '9'); }
bool is_digit(char c) { return c >= '0' && c <= '9'; }

std::string describe_char(char c) {
  if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) >= 0x7f) {
    char buffer[8];
    std::snprintf(buffer, sizeof buffer, "0x%02x", static_cast<unsigned char>(c));
    return std::string("byte ") + buffer;
  }
  return std::string("'") + c + "'";
}

int column(std::size_t at) { return static_cast<int>(at) + 1; }

// Each reads the token that starts at text[i] (whose first character is c) into `token`
// and moves i past it.

void read_compare(std::string_view text, std::size_t& i, char c, Token& token) {
  const bool has_eq = i + 1 < text.size() && text[i + 1] == '=';
  token.kind = Token::Kind::compare;
  if (c == '=' && has_eq) token.op = CompareOp::eq;
  else if (c == '!' && has_eq) token.op = CompareOp::ne;
  else if (c == '<') token.op = has_eq ? CompareOp::le : CompareOp::lt;
  else if (c == '>') token.op = has_eq ? CompareOp::ge : CompareOp::gt;
  else if (c == '=')
    throw ExpressionError(token.column, "found '=', expected '==' (comparison)");
  else
    throw ExpressionError(token.column, "found '!', expected '!=' or the keyword not");
  const std::size_t length = (has_eq ? 2 : 1);
  token.text = std::string(text.substr(i, length));
  i += length;
}

void read_quoted(std::string_view text, std::size_t& i, char c, Token& token) {
  std::string value;
  std::size_t j = i + 1;
  bool closed = false;
  while (j < text.size()) {
    if (text[j] == '\\' && j + 1 < text.size()) {
      value += text[j + 1];
      j += 2;
    } else if (text[j] == c) {
      closed = true;
      ++j;
      break;
    } else {
      value += text[j++];
    }
  }
  if (!closed) throw ExpressionError(token.column, "found an unterminated string, expected a closing " + std::string(1, c));
  token.kind = Token::Kind::literal;
  token.literal = value;
  token.text = std::string(text.substr(i, j - i));
  i = j;
}

void read_number(std::string_view text, std::size_t& i, char c, Token& token) {
  std::size_t j = i + 1;
  bool is_float = (c == '.');
  while (j < text.size() && (is_digit(text[j]) || text[j] == '.' || text[j] == 'e' || text[j] == 'E' ||
                             ((text[j] == '-' || text[j] == '+') && (text[j - 1] == 'e' || text[j - 1] == 'E')))) {
    if (text[j] == '.' || text[j] == 'e' || text[j] == 'E') is_float = true;
    ++j;
  }
  const std::string number(text.substr(i, j - i));
  if (j < text.size() && is_name_start(text[j]))
    throw ExpressionError(column(j), "found " + describe_char(text[j]) + " inside the number " + number + ", expected a digit, an operator or a space");
  const char* first = number.data() + (number[0] == '+' ? 1 : 0);
  const char* last = number.data() + number.size();
  token.kind = Token::Kind::literal;
  if (is_float) {
    double v = 0;
    auto result = std::from_chars(first, last, v);
    if (result.ec != std::errc() || result.ptr != last)
      throw ExpressionError(token.column, "found '" + number + "', expected a number");
    token.literal = v;
  } else {
    std::int64_t v = 0;
    auto result = std::from_chars(first, last, v);
    if (result.ec == std::errc::result_out_of_range)
      throw ExpressionError(token.column, "found '" + number + "', expected an integer within 64 bits");
    if (result.ec != std::errc() || result.ptr != last)
      throw ExpressionError(token.column, "found '" + number + "', expected a number");
    token.literal = v;
  }
  token.text = number;
  i = j;
}

void read_name(std::string_view text, std::size_t& i, Token& token) {
  std::size_t j = i;
  while (true) {
    while (j < text.size() && is_name_char(text[j])) ++j;
    if (j + 1 < text.size() && text[j] == '.' && is_name_start(text[j + 1])) {
      ++j;
      continue;
    }
    if (j < text.size() && text[j] == '.')
      throw ExpressionError(column(j + 1), "found " + (j + 1 < text.size() ? describe_char(text[j + 1]) : std::string("the end")) +
                                               " after '.', expected the rest of a dotted name (object.attribute)");
    break;
  }
  token.text = std::string(text.substr(i, j - i));
  if (token.text == "and") token.kind = Token::Kind::kw_and;
  else if (token.text == "or") token.kind = Token::Kind::kw_or;
  else if (token.text == "not") token.kind = Token::Kind::kw_not;
  else if (token.text == "in") token.kind = Token::Kind::kw_in;
  else if (token.text == "true" || token.text == "false") {
    token.kind = Token::Kind::literal;
    token.literal = (token.text == "true");
  } else if (token.text == "AND" || token.text == "OR" || token.text == "NOT") {
    throw ExpressionError(token.column, "found '" + token.text + "', expected lower-case " + [&] {
      std::string lower = token.text;
      std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
      return lower;
    }());
  } else token.kind = Token::Kind::name;
  i = j;
}

bool starts_number(std::string_view text, std::size_t i) {
  const char c = text[i];
  return is_digit(c) || ((c == '-' || c == '+') && i + 1 < text.size() && (is_digit(text[i + 1]) || text[i + 1] == '.')) ||
         (c == '.' && i + 1 < text.size() && is_digit(text[i + 1]));
}

}  // namespace

std::vector<Token> tokenize(std::string_view text) {
  std::vector<Token> tokens;
  std::size_t i = 0;
  while (i < text.size()) {
    const char c = text[i];
    if (c == ' ' || c == '\t' || c == '\n' || c == '\r') {
      ++i;
      continue;
    }
    Token token;
    token.column = column(i);
    auto single = [&](Token::Kind kind) {
      token.kind = kind;
      token.text = std::string(1, c);
      ++i;
    };
    if (c == '(') single(Token::Kind::lparen);
    else if (c == ')') single(Token::Kind::rparen);
    else if (c == '[') single(Token::Kind::lbracket);
    else if (c == ']') single(Token::Kind::rbracket);
    else if (c == ',') single(Token::Kind::comma);
    else if (c == '=' || c == '!' || c == '<' || c == '>') read_compare(text, i, c, token);
    else if (c == '"' || c == '\'') read_quoted(text, i, c, token);
    else if (starts_number(text, i)) read_number(text, i, c, token);
    else if (is_name_start(c)) read_name(text, i, token);
    else if (c == '&' || c == '|')
      throw ExpressionError(token.column, "found " + describe_char(c) + ", expected the keyword " + (c == '&' ? "and" : "or"));
    else
      throw ExpressionError(token.column, "found " + describe_char(c) + ", expected a name, a literal, an operator or a parenthesis");
    tokens.push_back(std::move(token));
  }
  Token end;
  end.kind = Token::Kind::end;
  end.column = static_cast<int>(text.size()) + 1;
  tokens.push_back(end);
  return tokens;
}

std::string describe_token(const Token& token) {
  if (token.kind == Token::Kind::end) return "the end of the expression";
  return "'" + token.text + "'";
}

}  // namespace aura::task::detail
