// aura/task/expression.hpp -- the condition language of preconditions, effects and safety
// rules (docs/configuration.md, "Expressions").
//
//   expr    := or
//   or      := and { "or" and }
//   and     := unary { "and" unary }
//   unary   := "not" unary | primary
//   primary := "(" expr ")" | operand [ cmp operand | "in" "[" operand {"," operand} "]" ]
//   cmp     := "==" | "!=" | "<" | "<=" | ">" | ">="
//   operand := true | false | number | "quoted string" | 'quoted string' | name
//   name    := [A-Za-z_][A-Za-z0-9_]* { "." [A-Za-z_][A-Za-z0-9_]* }
//
// A name on the left of a comparison (or standing alone, as a boolean) is a field: a state
// variable, `<object>.location`, `<object>.<attribute>`, `<agent>.status` or
// `steps.<node_id>`. A name on the right, or in an `in [...]` list, is a field when one of
// that name exists and otherwise the string it spells (so `location == storage_area`
// compares with the string "storage_area"). bind() decides this once, at load time.
//
// Parsing is done once (parse() throws ExpressionError with a 1-based column). bind()
// checks every field and literal against the field types of a task. Evaluation needs only
// a FieldResolver, so it works without the world model (tests use MapResolver).
// Evaluation is three-valued: a field the resolver does not know makes its comparison
// unknown; `not unknown` is unknown; the expression holds only when it is true.
// Expression is a value type (copyable, immutable after bind()).
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>

namespace aura::task {

// A field or literal value. int64 and double compare with each other numerically.
using Value = std::variant<bool, std::int64_t, double, std::string>;

enum class ValueType { boolean, integer, number, string };
const char* to_string(ValueType type);
ValueType type_of(const Value& value);
// true, 3, 0.5, storage_area (strings unquoted) -- for traces and messages.
std::string format_value(const Value& value);
// Same as format_value but strings quoted ("storage_area") -- for "found X" messages.
std::string describe_value(const Value& value);
// Numeric values compare by number (1 == 1.0); otherwise type and value must match.
bool values_equal(const Value& a, const Value& b);
nlohmann::json to_json(const Value& value);
// Scalars only (boolean, integer, number, string); nullopt for null/array/object.
std::optional<Value> value_from_json(const nlohmann::json& json);

// Looks up the current value of a field. nullopt = no such field / not known now.
struct FieldResolver {
  virtual ~FieldResolver() = default;
  virtual std::optional<Value> lookup(std::string_view field) const = 0;
};

// A resolver over a plain map (tests, offline tools).
class MapResolver final : public FieldResolver {
 public:
  MapResolver() = default;
  explicit MapResolver(std::map<std::string, Value, std::less<>> values) : values_(std::move(values)) {}
  void set(std::string field, Value value) { values_.insert_or_assign(std::move(field), std::move(value)); }
  std::optional<Value> lookup(std::string_view field) const override;
  const std::map<std::string, Value, std::less<>>& values() const { return values_; }

 private:
  std::map<std::string, Value, std::less<>> values_;
};

// The declared type of a field; `allowed` lists the only permitted string values (enum
// values, location ids, step statuses) and is empty when any string is allowed. Numeric
// bounds apply to integer and number fields.
struct FieldType {
  ValueType type = ValueType::string;
  std::vector<std::string> allowed;
  std::optional<double> minimum;
  std::optional<double> maximum;
};

struct FieldTypeResolver {
  virtual ~FieldTypeResolver() = default;
  virtual std::optional<FieldType> type_of(std::string_view field) const = 0;
};

// A syntax error: 1-based column into the expression text.
class ExpressionError : public std::runtime_error {
 public:
  ExpressionError(int column, const std::string& detail);
  int column() const { return column_; }
  const std::string& detail() const { return detail_; }

 private:
  int column_;
  std::string detail_;
};

// A problem bind() found (unknown field, wrong type, value not allowed).
struct ExpressionIssue {
  int column = 0;  // 1-based; 0 when the expression was built from a map
  std::string message;
};

enum class CompareOp { eq, ne, lt, le, gt, ge };
const char* to_string(CompareOp op);  // "==", "!=", ...

struct Operand {
  enum class Kind {
    field,    // a world-model field
    literal,  // a constant
    name,     // a bare identifier not yet bound: a field if it exists, else a string
  };
  Kind kind = Kind::literal;
  std::string name;  // field or name text
  Value literal;     // for literal
  int column = 0;
};

struct ExprNode {
  enum class Kind {
    compare,  // lhs op rhs
    in_list,  // lhs in [list...]
    all_of,   // children joined by and (no children = true)
    any_of,   // children joined by or
    negate,   // not children[0]
    truth,    // lhs alone: a boolean field or literal
  };
  Kind kind = Kind::all_of;
  CompareOp op = CompareOp::eq;
  Operand lhs;
  Operand rhs;
  std::vector<Operand> list;
  std::vector<std::size_t> children;  // indices into Expression::nodes()
  int column = 0;
};

// One field read during an evaluation, in first-read order.
struct Fact {
  std::string field;
  std::optional<Value> value;  // nullopt: the resolver did not know it
};

struct Evaluation {
  bool holds = false;    // true only when the expression is definitely true
  bool unknown = false;  // some unknown field left the result undetermined
  std::vector<Fact> facts;
};

class Expression {
 public:
  Expression();  // the empty conjunction: always true

  // Throws ExpressionError on a syntax error.
  static Expression parse(std::string_view text);
  // The map form {field: value, ...}: every field equals its value (in the given order).
  static Expression all_equal(const std::vector<std::pair<std::string, Value>>& terms);

  // Resolves names to fields or strings, then checks that every field exists and every
  // comparison has operands of compatible types (strings against `allowed`, numbers
  // within bounds). Returns every issue found (empty = valid).
  std::vector<ExpressionIssue> bind(const FieldTypeResolver& types);

  bool holds(const FieldResolver& fields) const { return evaluate(fields).holds; }
  Evaluation evaluate(const FieldResolver& fields) const;

  // The terms of a conjunction of `field == literal` comparisons (the shape effects must
  // have); nullopt when the expression has any other shape.
  std::optional<std::vector<std::pair<std::string, Value>>> as_assignments() const;

  // Every field the expression reads, sorted, unique (after bind(); before it, names on
  // the right of comparisons are not included).
  std::vector<std::string> fields() const;
  bool always_true() const;
  // The source text (or, for all_equal, a rendering of it).
  const std::string& text() const { return text_; }
  // A canonical rendering: `(a == 1 and not (b in [x, y]))`.
  std::string to_string() const;

  const std::vector<ExprNode>& nodes() const { return nodes_; }
  std::size_t root() const { return root_; }

 private:
  friend class ExpressionParser;
  std::string text_;
  std::vector<ExprNode> nodes_;
  std::size_t root_ = 0;
};

}  // namespace aura::task
