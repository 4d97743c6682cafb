// Internal to aura_task: the condition language's tokens (expression.cpp parses them).
// tokenize() splits a condition's text into tokens ending with one of kind `end`; a text
// that is no sequence of tokens throws ExpressionError with the 1-based column and a
// "found X, expected Y" detail.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "aura/task/expression.hpp"

namespace aura::task::detail {

struct Token {
  enum class Kind { end, lparen, rparen, lbracket, rbracket, comma, compare, kw_and, kw_or,
                    kw_not, kw_in, literal, name };
  Kind kind = Kind::end;
  CompareOp op = CompareOp::eq;
  Value literal;
  std::string text;
  int column = 1;
};

std::vector<Token> tokenize(std::string_view text);
// "'text'", or "the end of the expression".
std::string describe_token(const Token& token);

}  // namespace aura::task::detail
