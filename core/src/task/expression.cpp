// The condition language: tokenizer, recursive-descent parser, binder (name resolution and
// type checks against a task's fields) and a three-valued evaluator.
#include "aura/task/expression.hpp"

#include "expression_lexer.hpp"
#include "value_ops.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <set>

namespace aura::task {

namespace {

using detail::as_double;
using detail::describe_token;
using detail::format_double;
using detail::is_numeric;
using detail::Token;
using detail::tokenize;

constexpr int kMaxDepth = 64;

}  // namespace

// ---- parser ------------------------------------------------------------------------------

class ExpressionParser {
 public:
  ExpressionParser(Expression& out, std::vector<Token> tokens) : out_(out), tokens_(std::move(tokens)) {}

  void run() {
    out_.root_ = parse_or(0);
    if (peek().kind != Token::Kind::end)
      throw ExpressionError(peek().column, "found " + describe_token(peek()) + ", expected and, or, or the end of the expression");
  }

 private:
  const Token& peek() const { return tokens_[position_]; }
  const Token& next() { return tokens_[position_++]; }

  std::size_t add(ExprNode node) {
    out_.nodes_.push_back(std::move(node));
    return out_.nodes_.size() - 1;
  }

  void check_depth(int depth) const {
    if (depth > kMaxDepth)
      throw ExpressionError(peek().column, "found nesting deeper than " + std::to_string(kMaxDepth) + " levels, expected a simpler expression");
  }

  std::size_t parse_or(int depth) {
    check_depth(depth);
    const int column = peek().column;
    std::vector<std::size_t> terms{parse_and(depth + 1)};
    while (peek().kind == Token::Kind::kw_or) {
      next();
      terms.push_back(parse_and(depth + 1));
    }
    if (terms.size() == 1) return terms[0];
    ExprNode node;
    node.kind = ExprNode::Kind::any_of;
    node.children = std::move(terms);
    node.column = column;
    return add(std::move(node));
  }

  std::size_t parse_and(int depth) {
    check_depth(depth);
    const int column = peek().column;
    std::vector<std::size_t> terms{parse_unary(depth + 1)};
    while (peek().kind == Token::Kind::kw_and) {
      next();
      terms.push_back(parse_unary(depth + 1));
    }
    if (terms.size() == 1) return terms[0];
    ExprNode node;
    node.kind = ExprNode::Kind::all_of;
    node.children = std::move(terms);
    node.column = column;
    return add(std::move(node));
  }

  std::size_t parse_unary(int depth) {
    check_depth(depth);
    if (peek().kind == Token::Kind::kw_not) {
      const int column = next().column;
      ExprNode node;
      node.kind = ExprNode::Kind::negate;
      node.children = {parse_unary(depth + 1)};
      node.column = column;
      return add(std::move(node));
    }
    return parse_primary(depth + 1);
  }

  Operand parse_operand(const char* expected) {
    const Token& token = peek();
    Operand operand;
    operand.column = token.column;
    if (token.kind == Token::Kind::literal) {
      operand.kind = Operand::Kind::literal;
      operand.literal = token.literal;
    } else if (token.kind == Token::Kind::name) {
      operand.kind = Operand::Kind::name;
      operand.name = token.text;
    } else {
      throw ExpressionError(token.column, "found " + describe_token(token) + ", expected " + expected);
    }
    next();
    return operand;
  }

  std::size_t parse_primary(int depth) {
    check_depth(depth);
    if (peek().kind == Token::Kind::lparen) {
      const Token& open = next();
      const std::size_t inner = parse_or(depth + 1);
      if (peek().kind != Token::Kind::rparen)
        throw ExpressionError(peek().column, "found " + describe_token(peek()) + ", expected ')' to close the '(' at column " +
                                                 std::to_string(open.column));
      next();
      return inner;
    }
    ExprNode node;
    node.column = peek().column;
    node.lhs = parse_operand("a field name, a literal, not or '('");
    if (peek().kind == Token::Kind::compare) {
      node.kind = ExprNode::Kind::compare;
      node.op = next().op;
      node.rhs = parse_operand("a field name or a literal after the comparison");
    } else if (peek().kind == Token::Kind::kw_in) {
      node.kind = ExprNode::Kind::in_list;
      next();
      if (peek().kind != Token::Kind::lbracket)
        throw ExpressionError(peek().column, "found " + describe_token(peek()) + ", expected '[' after in");
      next();
      if (peek().kind == Token::Kind::rbracket)
        throw ExpressionError(peek().column, "found ']', expected at least one value in the list");
      node.list.push_back(parse_operand("a value in the list"));
      while (peek().kind == Token::Kind::comma) {
        next();
        node.list.push_back(parse_operand("a value after ','"));
      }
      if (peek().kind != Token::Kind::rbracket)
        throw ExpressionError(peek().column, "found " + describe_token(peek()) + ", expected ',' or ']'");
      next();
    } else {
      node.kind = ExprNode::Kind::truth;
    }
    return add(std::move(node));
  }

  Expression& out_;
  std::vector<Token> tokens_;
  std::size_t position_ = 0;
};

Expression::Expression() {
  ExprNode node;
  node.kind = ExprNode::Kind::all_of;
  nodes_.push_back(node);
  root_ = 0;
  text_ = "true";
}

Expression Expression::parse(std::string_view text) {
  Expression expression;
  expression.nodes_.clear();
  expression.text_ = std::string(text);
  std::vector<Token> tokens = tokenize(text);
  if (tokens.size() == 1) throw ExpressionError(1, "found an empty expression, expected a condition");
  ExpressionParser parser(expression, std::move(tokens));
  parser.run();
  return expression;
}

Expression Expression::all_equal(const std::vector<std::pair<std::string, Value>>& terms) {
  Expression expression;
  expression.nodes_.clear();
  ExprNode conjunction;
  conjunction.kind = ExprNode::Kind::all_of;
  for (const auto& [field, value] : terms) {
    ExprNode node;
    node.kind = ExprNode::Kind::compare;
    node.op = CompareOp::eq;
    node.lhs.kind = Operand::Kind::field;
    node.lhs.name = field;
    node.rhs.kind = Operand::Kind::literal;
    node.rhs.literal = value;
    expression.nodes_.push_back(std::move(node));
    conjunction.children.push_back(expression.nodes_.size() - 1);
  }
  expression.nodes_.push_back(std::move(conjunction));
  expression.root_ = expression.nodes_.size() - 1;
  expression.text_ = terms.empty() ? "true" : expression.to_string();
  return expression;
}

// ---- binder ------------------------------------------------------------------------------

namespace {

struct SideType {
  ValueType type;
  const FieldType* field = nullptr;  // when the side is a field
  std::string field_name;
};

std::string join_allowed(const std::vector<std::string>& allowed) {
  std::string out;
  const std::size_t shown = std::min<std::size_t>(allowed.size(), 12);
  for (std::size_t i = 0; i < shown; ++i) {
    if (i) out += ", ";
    out += allowed[i];
  }
  if (shown < allowed.size()) out += ", ... (" + std::to_string(allowed.size()) + " in all)";
  return out;
}

class Binder {
 public:
  Binder(const FieldTypeResolver& types, std::vector<ExpressionIssue>& issues) : types_(types), issues_(issues) {}

  // Resolves an operand; returns its type, or nullopt when it is an unknown field.
  std::optional<SideType> resolve(Operand& operand, bool may_be_string) {
    if (operand.kind == Operand::Kind::name) {
      if (lookup(operand.name)) {
        operand.kind = Operand::Kind::field;
      } else if (may_be_string) {
        operand.kind = Operand::Kind::literal;
        operand.literal = operand.name;
        operand.name.clear();
      } else {
        operand.kind = Operand::Kind::field;
      }
    }
    if (operand.kind == Operand::Kind::literal) return SideType{type_of(operand.literal), nullptr, {}};
    const FieldType* type = lookup(operand.name);
    if (!type) {
      issues_.push_back({operand.column, "found unknown field '" + operand.name +
                                             "', expected a state variable, <object>.location, <object>.<attribute>, "
                                             "<agent>.status or steps.<node_id>"});
      return std::nullopt;
    }
    return SideType{type->type, type, operand.name};
  }

  void check_literal_against(const SideType& field, const Operand& literal, bool check_bounds) {
    if (!field.field || literal.kind != Operand::Kind::literal) return;
    const FieldType& type = *field.field;
    if (const auto* s = std::get_if<std::string>(&literal.literal)) {
      if (!type.allowed.empty() && std::find(type.allowed.begin(), type.allowed.end(), *s) == type.allowed.end())
        issues_.push_back({literal.column, "found " + describe_value(literal.literal) + " for " + field.field_name +
                                               ", expected one of: " + join_allowed(type.allowed)});
    } else if (check_bounds && is_numeric(type_of(literal.literal))) {
      const double v = as_double(literal.literal);
      if ((type.minimum && v < *type.minimum) || (type.maximum && v > *type.maximum)) {
        std::string range = "[" + (type.minimum ? format_double(*type.minimum) : std::string("-inf")) + ", " +
                            (type.maximum ? format_double(*type.maximum) : std::string("inf")) + "]";
        issues_.push_back({literal.column, "found " + format_value(literal.literal) + " for " + field.field_name +
                                               ", expected a value within " + range});
      }
      if (type.type == ValueType::integer && type_of(literal.literal) == ValueType::number && v != std::floor(v))
        issues_.push_back({literal.column, "found " + format_value(literal.literal) + " for the integer field " +
                                               field.field_name + ", expected a whole number"});
    }
  }

  bool compatible(ValueType a, ValueType b) const { return a == b || (is_numeric(a) && is_numeric(b)); }

  std::string side_name(const SideType& side, const Operand& operand) const {
    if (side.field) return "the " + std::string(to_string(side.type)) + " field " + side.field_name;
    return "the " + std::string(to_string(side.type)) + " " + describe_value(operand.literal);
  }

  void bind_node(std::vector<ExprNode>& nodes, std::size_t index) {
    ExprNode& node = nodes[index];
    switch (node.kind) {
      case ExprNode::Kind::all_of:
      case ExprNode::Kind::any_of:
      case ExprNode::Kind::negate: {
        const std::vector<std::size_t> children = node.children;
        for (std::size_t child : children) bind_node(nodes, child);
        return;
      }
      case ExprNode::Kind::truth: {
        auto side = resolve(node.lhs, false);
        if (side && side->type != ValueType::boolean)
          issues_.push_back({node.lhs.column, "found " + side_name(*side, node.lhs) +
                                                  " used as a condition, expected a boolean or a comparison (== != < <= > >= in)"});
        return;
      }
      case ExprNode::Kind::compare: {
        auto lhs = resolve(node.lhs, false);
        auto rhs = resolve(node.rhs, true);
        if (!lhs || !rhs) return;
        const bool ordering = node.op != CompareOp::eq && node.op != CompareOp::ne;
        if (ordering && (!is_numeric(lhs->type) || !is_numeric(rhs->type))) {
          const bool left_bad = !is_numeric(lhs->type);
          issues_.push_back({left_bad ? node.lhs.column : node.rhs.column,
                             "found " + side_name(left_bad ? *lhs : *rhs, left_bad ? node.lhs : node.rhs) + " in '" +
                                 to_string(node.op) + "', expected an integer or number (ordering compares numbers only)"});
          return;
        }
        if (!compatible(lhs->type, rhs->type)) {
          issues_.push_back({node.rhs.column, "found " + side_name(*rhs, node.rhs) + " compared with " +
                                                  side_name(*lhs, node.lhs) + ", expected a " + to_string(lhs->type)});
          return;
        }
        check_literal_against(*lhs, node.rhs, !ordering);
        check_literal_against(*rhs, node.lhs, !ordering);
        return;
      }
      case ExprNode::Kind::in_list: {
        auto lhs = resolve(node.lhs, false);
        for (Operand& item : node.list) {
          auto side = resolve(item, true);
          if (!lhs || !side) continue;
          if (!compatible(lhs->type, side->type)) {
            issues_.push_back({item.column, "found " + side_name(*side, item) + " in the list for " +
                                                side_name(*lhs, node.lhs) + ", expected a " + to_string(lhs->type)});
            continue;
          }
          check_literal_against(*lhs, item, true);
        }
        return;
      }
    }
  }

 private:
  const FieldType* lookup(const std::string& name) {
    auto it = cache_.find(name);
    if (it == cache_.end()) it = cache_.emplace(name, types_.type_of(name)).first;
    return it->second ? &*it->second : nullptr;
  }

  const FieldTypeResolver& types_;
  std::vector<ExpressionIssue>& issues_;
  std::map<std::string, std::optional<FieldType>, std::less<>> cache_;
};

}  // namespace

std::vector<ExpressionIssue> Expression::bind(const FieldTypeResolver& types) {
  std::vector<ExpressionIssue> issues;
  Binder binder(types, issues);
  binder.bind_node(nodes_, root_);
  std::stable_sort(issues.begin(), issues.end(), [](const auto& a, const auto& b) { return a.column < b.column; });
  return issues;
}

// ---- evaluator ---------------------------------------------------------------------------

namespace {

enum class Truth { no, yes, unknown };

class Evaluator {
 public:
  Evaluator(const std::vector<ExprNode>& nodes, const FieldResolver& fields, std::vector<Fact>& facts)
      : nodes_(nodes), fields_(fields), facts_(facts) {}

  Truth eval(std::size_t index) const {
    const ExprNode& node = nodes_[index];
    switch (node.kind) {
      case ExprNode::Kind::all_of: {
        Truth result = Truth::yes;
        for (std::size_t child : node.children) {
          const Truth t = eval(child);
          if (t == Truth::no) return Truth::no;
          if (t == Truth::unknown) result = Truth::unknown;
        }
        return result;
      }
      case ExprNode::Kind::any_of: {
        Truth result = Truth::no;
        for (std::size_t child : node.children) {
          const Truth t = eval(child);
          if (t == Truth::yes) return Truth::yes;
          if (t == Truth::unknown) result = Truth::unknown;
        }
        return result;
      }
      case ExprNode::Kind::negate: {
        const Truth t = eval(node.children.at(0));
        if (t == Truth::unknown) return t;
        return t == Truth::yes ? Truth::no : Truth::yes;
      }
      case ExprNode::Kind::truth: {
        auto v = value(node.lhs, false);
        if (!v) return Truth::unknown;
        const auto* b = std::get_if<bool>(&*v);
        return b && *b ? Truth::yes : Truth::no;
      }
      case ExprNode::Kind::compare: {
        auto a = value(node.lhs, false);
        auto b = value(node.rhs, true);
        if (!a || !b) return Truth::unknown;
        return compare(node.op, *a, *b) ? Truth::yes : Truth::no;
      }
      case ExprNode::Kind::in_list: {
        auto a = value(node.lhs, false);
        if (!a) return Truth::unknown;
        Truth result = Truth::no;
        for (const Operand& item : node.list) {
          auto b = value(item, true);
          if (!b) result = Truth::unknown;
          else if (values_equal(*a, *b)) return Truth::yes;
        }
        return result;
      }
    }
    return Truth::unknown;
  }

 private:
  static bool compare(CompareOp op, const Value& a, const Value& b) {
    if (op == CompareOp::eq) return values_equal(a, b);
    if (op == CompareOp::ne) return !values_equal(a, b);
    if (!is_numeric(type_of(a)) || !is_numeric(type_of(b))) return false;
    const bool both_int = type_of(a) == ValueType::integer && type_of(b) == ValueType::integer;
    auto cmp = [&](auto x, auto y) {
      switch (op) {
        case CompareOp::lt: return x < y;
        case CompareOp::le: return x <= y;
        case CompareOp::gt: return x > y;
        case CompareOp::ge: return x >= y;
        default: return false;
      }
    };
    if (both_int) return cmp(std::get<std::int64_t>(a), std::get<std::int64_t>(b));
    return cmp(as_double(a), as_double(b));
  }

  std::optional<Value> value(const Operand& operand, bool may_be_string) const {
    if (operand.kind == Operand::Kind::literal) return operand.literal;
    std::optional<Value> found = fields_.lookup(operand.name);
    if (!found && operand.kind == Operand::Kind::name && may_be_string) return Value(operand.name);
    record(operand.name, found);
    return found;
  }

  void record(const std::string& field, const std::optional<Value>& found) const {
    for (const Fact& fact : facts_)
      if (fact.field == field) return;
    facts_.push_back({field, found});
  }

  const std::vector<ExprNode>& nodes_;
  const FieldResolver& fields_;
  std::vector<Fact>& facts_;
};

void render(const std::vector<ExprNode>& nodes, std::size_t index, std::string& out) {
  const ExprNode& node = nodes[index];
  auto operand = [&](const Operand& o) {
    if (o.kind == Operand::Kind::literal) {
      if (std::holds_alternative<std::string>(o.literal)) out += describe_value(o.literal);
      else out += format_value(o.literal);
    } else {
      out += o.name;
    }
  };
  auto group = [&](const char* joiner) {
    if (node.children.empty()) {
      out += "true";
      return;
    }
    if (node.children.size() > 1) out += '(';
    for (std::size_t i = 0; i < node.children.size(); ++i) {
      if (i) out += joiner;
      render(nodes, node.children[i], out);
    }
    if (node.children.size() > 1) out += ')';
  };
  switch (node.kind) {
    case ExprNode::Kind::all_of: group(" and "); return;
    case ExprNode::Kind::any_of: group(" or "); return;
    case ExprNode::Kind::negate:
      out += "not ";
      render(nodes, node.children.at(0), out);
      return;
    case ExprNode::Kind::truth: operand(node.lhs); return;
    case ExprNode::Kind::compare:
      operand(node.lhs);
      out += ' ';
      out += to_string(node.op);
      out += ' ';
      operand(node.rhs);
      return;
    case ExprNode::Kind::in_list:
      operand(node.lhs);
      out += " in [";
      for (std::size_t i = 0; i < node.list.size(); ++i) {
        if (i) out += ", ";
        operand(node.list[i]);
      }
      out += ']';
      return;
  }
}

}  // namespace

Evaluation Expression::evaluate(const FieldResolver& fields) const {
  Evaluation result;
  Evaluator evaluator(nodes_, fields, result.facts);
  const Truth truth = evaluator.eval(root_);
  result.holds = truth == Truth::yes;
  result.unknown = truth == Truth::unknown;
  return result;
}

std::optional<std::vector<std::pair<std::string, Value>>> Expression::as_assignments() const {
  std::vector<std::pair<std::string, Value>> terms;
  auto term = [&](const ExprNode& node) {
    if (node.kind != ExprNode::Kind::compare || node.op != CompareOp::eq || node.lhs.kind != Operand::Kind::field ||
        node.rhs.kind != Operand::Kind::literal)
      return false;
    terms.emplace_back(node.lhs.name, node.rhs.literal);
    return true;
  };
  const ExprNode& root = nodes_[root_];
  if (root.kind == ExprNode::Kind::all_of) {
    for (std::size_t child : root.children)
      if (!term(nodes_[child])) return std::nullopt;
  } else if (!term(root)) {
    return std::nullopt;
  }
  return terms;
}

std::vector<std::string> Expression::fields() const {
  std::set<std::string> names;
  auto add = [&](const Operand& o) {
    if (o.kind == Operand::Kind::field) names.insert(o.name);
  };
  for (const ExprNode& node : nodes_) {
    if (node.kind == ExprNode::Kind::compare || node.kind == ExprNode::Kind::truth || node.kind == ExprNode::Kind::in_list) {
      add(node.lhs);
      if (node.kind == ExprNode::Kind::compare) add(node.rhs);
      for (const Operand& o : node.list) add(o);
      if (node.lhs.kind == Operand::Kind::name) names.insert(node.lhs.name);
    }
  }
  return {names.begin(), names.end()};
}

bool Expression::always_true() const {
  const ExprNode& root = nodes_[root_];
  return root.kind == ExprNode::Kind::all_of && root.children.empty();
}

std::string Expression::to_string() const {
  std::string out;
  render(nodes_, root_, out);
  return out;
}

}  // namespace aura::task
