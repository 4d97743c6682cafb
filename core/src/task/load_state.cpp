// state_schema.json: the task's variables, each default checked against its type.
#include "loader_impl.hpp"

#include <cmath>

namespace aura::task::detail {

void Loader::build_state(const Document& doc) {
  task_.state_schema_json = doc.json;
  const json* variables = member(doc.json, "variables");
  if (!variables || !variables->is_object()) return;
  for (const auto& [name, v] : variables->items()) {
    if (!v.is_object()) continue;
    const std::string at = child("/variables", name);
    Variable variable;
    variable.name = name;
    variable.description = string_or(v, "description");
    const std::string type = string_or(v, "type");
    if (type == "boolean") variable.type = VariableType::boolean;
    else if (type == "integer") variable.type = VariableType::integer;
    else if (type == "number") variable.type = VariableType::number;
    else if (type == "string") variable.type = VariableType::string;
    else if (type == "enum") variable.type = VariableType::enumeration;
    else continue;  // the schema reported it
    variable.values = strings_of(v, "values");
    variable.owners = strings_of(v, "owners");
    variable.minimum = number_of(v, "minimum");
    variable.maximum = number_of(v, "maximum");
    const bool numeric = variable.type == VariableType::integer || variable.type == VariableType::number;

    if (variable.type == VariableType::enumeration && !member(v, "values"))
      error(doc, at, "missing \"values\", expected the list of allowed values for an enum variable");
    if (variable.type != VariableType::enumeration && member(v, "values"))
      error(doc, child(at, "values"), "found \"values\" on a " + type + " variable, expected it only with \"type\": \"enum\"");
    if (!numeric) {
      if (member(v, "minimum")) error(doc, child(at, "minimum"), "found \"minimum\" on a " + type + " variable, expected it only on integer or number");
      if (member(v, "maximum")) error(doc, child(at, "maximum"), "found \"maximum\" on a " + type + " variable, expected it only on integer or number");
    }
    if (variable.minimum && variable.maximum && *variable.minimum > *variable.maximum)
      error(doc, child(at, "maximum"), "found maximum " + format_value(Value(*variable.maximum)) + " below minimum " +
                                           format_value(Value(*variable.minimum)) + ", expected minimum <= maximum");

    variable.default_value = implicit_default(variable);
    if (const json* d = member(v, "default")) {
      if (auto value = checked_default(doc, child(at, "default"), variable, *d)) variable.default_value = *value;
    }
    task_.state.variables.push_back(std::move(variable));
  }
}

Value Loader::implicit_default(const Variable& variable) {
  switch (variable.type) {
    case VariableType::boolean: return false;
    case VariableType::integer: return static_cast<std::int64_t>(variable.minimum ? std::ceil(*variable.minimum) : 0.0);
    case VariableType::number: return variable.minimum ? *variable.minimum : 0.0;
    case VariableType::string: return std::string();
    case VariableType::enumeration: return variable.values.empty() ? std::string() : variable.values.front();
  }
  return false;
}

std::optional<Value> Loader::checked_default(const Document& doc, const std::string& at, const Variable& variable, const json& d) {
  auto value = value_from_json(d);
  if (!value) return std::nullopt;  // the schema reported it
  const char* expected = to_string(variable.type);
  switch (variable.type) {
    case VariableType::boolean:
      if (!d.is_boolean()) return mismatch(doc, at, d, "a boolean (the variable is boolean)");
      return value;
    case VariableType::integer:
      if (!d.is_number_integer()) return mismatch(doc, at, d, "an integer (the variable is integer)");
      break;
    case VariableType::number:
      if (!d.is_number()) return mismatch(doc, at, d, "a number (the variable is number)");
      value = Value(d.get<double>());
      break;
    case VariableType::string:
      if (!d.is_string()) return mismatch(doc, at, d, "a string (the variable is string)");
      return value;
    case VariableType::enumeration: {
      if (!d.is_string()) return mismatch(doc, at, d, std::string("one of ") + join(variable.values));
      const std::string s = d.get<std::string>();
      if (!variable.values.empty() && std::find(variable.values.begin(), variable.values.end(), s) == variable.values.end())
        return mismatch(doc, at, d, "one of the variable's values: " + join(variable.values));
      return value;
    }
  }
  (void)expected;
  const double n = d.get<double>();
  if ((variable.minimum && n < *variable.minimum) || (variable.maximum && n > *variable.maximum))
    return mismatch(doc, at, d, "a value within [" + (variable.minimum ? format_value(Value(*variable.minimum)) : "-inf") + ", " +
                                    (variable.maximum ? format_value(Value(*variable.maximum)) : "inf") + "]");
  return value;
}

std::optional<Value> Loader::mismatch(const Document& doc, const std::string& at, const json& found, const std::string& expected) {
  error(doc, at, "found " + describe_json(found) + ", expected " + expected);
  return std::nullopt;
}

}  // namespace aura::task::detail
