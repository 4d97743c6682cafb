// Values of task fields and literals: their types, text, equality and JSON form
// (aura/task/expression.hpp), and the numeric helpers the binder and evaluator share
// (value_ops.hpp).
#include "value_ops.hpp"

#include <charconv>
#include <cmath>

namespace aura::task {

namespace detail {

std::string format_double(double v) {
  char buffer[64];
  auto result = std::to_chars(buffer, buffer + sizeof buffer, v);
  std::string text(buffer, result.ptr);
  if (std::isfinite(v) && text.find_first_of(".eE") == std::string::npos) text += ".0";
  return text;
}

bool is_numeric(ValueType t) { return t == ValueType::integer || t == ValueType::number; }

double as_double(const Value& v) {
  if (const auto* i = std::get_if<std::int64_t>(&v)) return static_cast<double>(*i);
  return std::get<double>(v);
}

}  // namespace detail

using detail::as_double;
using detail::format_double;
using detail::is_numeric;

const char* to_string(ValueType type) {
  switch (type) {
    case ValueType::boolean: return "boolean";
    case ValueType::integer: return "integer";
    case ValueType::number: return "number";
    case ValueType::string: return "string";
  }
  return "?";
}

ValueType type_of(const Value& value) {
  switch (value.index()) {
    case 0: return ValueType::boolean;
    case 1: return ValueType::integer;
    case 2: return ValueType::number;
    default: return ValueType::string;
  }
}


std::string format_value(const Value& value) {
  switch (value.index()) {
    case 0: return std::get<bool>(value) ? "true" : "false";
    case 1: return std::to_string(std::get<std::int64_t>(value));
    case 2: return format_double(std::get<double>(value));
    default: return std::get<std::string>(value);
  }
}

std::string describe_value(const Value& value) {
  if (const auto* s = std::get_if<std::string>(&value)) return nlohmann::json(*s).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  return format_value(value);
}

bool values_equal(const Value& a, const Value& b) {
  const ValueType ta = type_of(a), tb = type_of(b);
  if (is_numeric(ta) && is_numeric(tb)) {
    if (ta == ValueType::integer && tb == ValueType::integer)
      return std::get<std::int64_t>(a) == std::get<std::int64_t>(b);
    return as_double(a) == as_double(b);
  }
  return a == b;
}

nlohmann::json to_json(const Value& value) {
  return std::visit([](const auto& v) { return nlohmann::json(v); }, value);
}

std::optional<Value> value_from_json(const nlohmann::json& json) {
  if (json.is_boolean()) return Value(json.get<bool>());
  if (json.is_number_integer()) {
    if (json.is_number_unsigned() && json.get<std::uint64_t>() > static_cast<std::uint64_t>(INT64_MAX))
      return Value(json.get<double>());
    return Value(json.get<std::int64_t>());
  }
  if (json.is_number_float()) return Value(json.get<double>());
  if (json.is_string()) return Value(json.get<std::string>());
  return std::nullopt;
}

std::optional<Value> MapResolver::lookup(std::string_view field) const {
  auto it = values_.find(field);
  if (it == values_.end()) return std::nullopt;
  return it->second;
}

ExpressionError::ExpressionError(int column, const std::string& detail)
    : std::runtime_error("column " + std::to_string(column) + ": " + detail),
      column_(column),
      detail_(detail) {}

const char* to_string(CompareOp op) {
  switch (op) {
    case CompareOp::eq: return "==";
    case CompareOp::ne: return "!=";
    case CompareOp::lt: return "<";
    case CompareOp::le: return "<=";
    case CompareOp::gt: return ">";
    case CompareOp::ge: return ">=";
  }
  return "?";
}

}  // namespace aura::task
