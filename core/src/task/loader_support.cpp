// The task loader's shared helpers (loader_support.hpp).
#include "loader_support.hpp"

#include <algorithm>

namespace aura::task::detail {

using nlohmann::json;

const json* member(const json& object, const char* key) {
  if (!object.is_object()) return nullptr;
  auto it = object.find(key);
  return it == object.end() ? nullptr : &*it;
}

std::string string_or(const json& object, const char* key, std::string fallback) {
  const json* v = member(object, key);
  return v && v->is_string() ? v->get<std::string>() : fallback;
}

std::vector<std::string> strings_of(const json& object, const char* key) {
  std::vector<std::string> out;
  const json* v = member(object, key);
  if (!v || !v->is_array()) return out;
  for (const json& item : *v)
    if (item.is_string()) out.push_back(item.get<std::string>());
  return out;
}

std::optional<double> number_of(const json& object, const char* key) {
  const json* v = member(object, key);
  if (v && v->is_number()) return v->get<double>();
  return std::nullopt;
}

std::string quote_text(std::string_view text) { return json(std::string(text)).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace); }

std::string join(const std::vector<std::string>& items, std::size_t limit) {
  std::string out;
  for (std::size_t i = 0; i < items.size() && i < limit; ++i) {
    if (i) out += ", ";
    out += items[i];
  }
  if (items.size() > limit) out += ", ... (" + std::to_string(items.size()) + " in all)";
  return out.empty() ? "(none)" : out;
}

namespace {
bool is_name_start(char c) { return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || c == '_'; }
bool is_name_char(char c) { return is_name_start(c) || (c >= '0' && c <= '9'); }
}  // namespace

std::vector<TokenAt> find_tokens(std::string_view text) {
  std::vector<TokenAt> out;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] != '{' || i + 1 >= text.size() || !is_name_start(text[i + 1])) continue;
    std::size_t j = i + 1;
    while (j < text.size() && is_name_char(text[j])) ++j;
    if (j < text.size() && text[j] == '}') {
      out.push_back({i, j + 1, std::string(text.substr(i + 1, j - i - 1))});
      i = j;
    }
  }
  return out;
}

std::string substitute(const std::string& text, const std::map<std::string, std::string>& values) {
  std::string out;
  std::size_t last = 0;
  for (const TokenAt& token : find_tokens(text)) {
    out.append(text, last, token.begin - last);
    auto found = values.find(token.name);
    out += found == values.end() ? text.substr(token.begin, token.end - token.begin) : found->second;
    last = token.end;
  }
  out.append(text, last, std::string::npos);
  return out;
}

// A condition (map or expression string) parsed and bound against the task's fields; every
// problem goes to `out` at `at` (map form: at the key).
Expression parse_condition_of(const Document& doc, const Task& task, const std::string& at, const json& value,
                              std::vector<Diagnostic>& out, bool* ok, bool bind) {
  if (ok) *ok = false;
  TaskFieldTypes types(task);
  if (!bind) {
    if (value.is_string()) {
      try {
        Expression::parse(value.get<std::string>());
      } catch (const ExpressionError& e) {
        Diagnostic d = doc.at(at, "invalid expression at column " + std::to_string(e.column()) + ": " + e.detail() + " in " +
                                      quote_text(value.get<std::string>()));
        if (!doc.yaml) d.column = e.column();
        out.push_back(std::move(d));
      }
    }
    return {};
  }
  if (value.is_object()) {
    std::vector<std::pair<std::string, Value>> terms;
    bool clean = true;
    for (const auto& [field, v] : value.items()) {
      auto scalar = value_from_json(v);
      if (!scalar) return {};  // the schema reported it
      Expression term = Expression::all_equal({{field, *scalar}});
      for (const ExpressionIssue& issue : term.bind(types)) {
        out.push_back(doc.at(child(at, field), issue.message));
        clean = false;
      }
      terms.emplace_back(field, *scalar);
    }
    Expression expression = Expression::all_equal(terms);
    expression.bind(types);
    if (ok) *ok = clean;
    return expression;
  }
  if (!value.is_string()) return {};
  const std::string text = value.get<std::string>();
  Expression expression;
  try {
    expression = Expression::parse(text);
  } catch (const ExpressionError& e) {
    Diagnostic d = doc.at(at, "invalid expression at column " + std::to_string(e.column()) + ": " + e.detail() + " in " +
                                  quote_text(text));
    if (!doc.yaml) d.column = e.column();
    out.push_back(std::move(d));
    return {};
  }
  const std::vector<ExpressionIssue> issues = expression.bind(types);
  for (const ExpressionIssue& issue : issues) {
    Diagnostic d = doc.at(at, "at column " + std::to_string(issue.column) + ": " + issue.message + " in " + quote_text(text));
    if (!doc.yaml) d.column = issue.column;
    out.push_back(std::move(d));
  }
  if (ok) *ok = issues.empty();
  return expression;
}

// Why `value` is not a valid argument of kind `kind` (nullopt = valid).
std::optional<std::string> parameter_problem(const Task& task_, ParameterKind kind, const Value& value) {
  const auto* s = std::get_if<std::string>(&value);
  switch (kind) {
    case ParameterKind::object:
      if (!s || !task_.scene.find_object(*s)) return "a scene object id";
      return std::nullopt;
    case ParameterKind::region:
      if (!s || !task_.scene.find_region(*s)) return "a region id";
      return std::nullopt;
    case ParameterKind::location: {
      const auto values = task_.scene.location_values();
      if (!s || std::find(values.begin(), values.end(), *s) == values.end()) return "a location (region id, agent id or unknown)";
      return std::nullopt;
    }
    case ParameterKind::string:
      if (!s) return "a string";
      return std::nullopt;
    case ParameterKind::number:
      if (type_of(value) != ValueType::number && type_of(value) != ValueType::integer) return "a number";
      return std::nullopt;
    case ParameterKind::integer:
      if (type_of(value) != ValueType::integer) return "an integer";
      return std::nullopt;
    case ParameterKind::boolean:
      if (type_of(value) != ValueType::boolean) return "a boolean";
      return std::nullopt;
  }
  return std::nullopt;
}

}  // namespace aura::task::detail
