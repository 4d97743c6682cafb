// JSON Schema validation: an instance against the compiled tree (schema_tree.hpp),
// collecting every violation with the instance's JSON pointer and a message of the form
// "found X, expected Y".
#include <algorithm>

#include "aura/json/diagnostic.hpp"
#include "schema_tree.hpp"

namespace aura::json::detail {
namespace {

using nlohmann::json;

class Validator {
 public:
  explicit Validator(std::vector<SchemaError>& out) : out_(out) {}

  void validate(const Node& node, const json& value, const std::string& pointer, int depth = 0) {
    if (depth > kMaxDepth) {
      add(pointer, "schema nesting deeper than " + std::to_string(kMaxDepth) + " (recursive $ref?)");
      return;
    }
    if (node.constant) {
      if (!*node.constant) add(pointer, "found " + describe_json(value, JsonWords::schema) + ", expected nothing here (schema is false)");
      return;
    }
    if (node.ref_target) validate(*node.ref_target, value, pointer, depth + 1);

    if (node.types != 0 && !type_matches(node.types, value)) {
      add(pointer, "found " + describe_json(value, JsonWords::schema) + ", expected " + describe_types(node.types));
      return;  // the other keywords would only repeat the same mistake
    }
    if (node.const_value && value != *node.const_value) {
      add(pointer, "found " + describe_json(value, JsonWords::schema) + ", expected " + render_literal(*node.const_value));
    }
    if (node.enum_values &&
        std::find(node.enum_values->begin(), node.enum_values->end(), value) == node.enum_values->end()) {
      std::string allowed;
      for (const auto& e : *node.enum_values) allowed += (allowed.empty() ? "" : ", ") + render_literal(e);
      add(pointer, "found " + describe_json(value, JsonWords::schema) + ", expected one of " + allowed);
    }

    if (value.is_object()) validate_object(node, value, pointer, depth);
    if (value.is_array()) validate_array(node, value, pointer, depth);
    if (value.is_number()) validate_number(node, value, pointer);
    if (value.is_string()) validate_string(node, value, pointer);

    for (const Node* sub : node.all_of) validate(*sub, value, pointer, depth + 1);
    if (!node.any_of.empty()) validate_any_of(node.any_of, value, pointer, depth);
    if (!node.one_of.empty()) validate_one_of(node.one_of, value, pointer, depth);
    if (node.not_schema && matches(*node.not_schema, value, pointer, depth)) {
      add(pointer, "found " + describe_json(value, JsonWords::schema) + ", expected it not to match the schema at " +
                       node.not_schema->schema_pointer);
    }
    if (node.if_schema) {
      if (matches(*node.if_schema, value, pointer, depth)) {
        if (node.then_schema) validate(*node.then_schema, value, pointer, depth + 1);
      } else if (node.else_schema) {
        validate(*node.else_schema, value, pointer, depth + 1);
      }
    }
  }

 private:
  static constexpr int kMaxDepth = 200;

  void add(const std::string& pointer, std::string message) {
    out_.push_back(SchemaError{pointer, std::move(message)});
  }

  std::vector<SchemaError> errors_of(const Node& node, const json& value, const std::string& pointer,
                                     int depth) {
    std::vector<SchemaError> errors;
    Validator(errors).validate(node, value, pointer, depth + 1);
    return errors;
  }

  bool matches(const Node& node, const json& value, const std::string& pointer, int depth) {
    return errors_of(node, value, pointer, depth).empty();
  }

  void validate_object(const Node& node, const json& value, const std::string& pointer, int depth) {
    for (const auto& name : node.required) {
      if (!value.contains(name)) add(pointer, "missing required field " + json_quoted(name));
    }
    for (const auto& [key, member] : value.items()) {
      const std::string at = child_pointer(pointer, key);
      if (node.property_names) {
        for (auto& e : errors_of(*node.property_names, json(key), at, depth)) {
          add(at, "invalid field name " + json_quoted(key) + ": " + e.message);
        }
      }
      bool covered = false;
      if (auto it = node.properties.find(key); it != node.properties.end()) {
        covered = true;
        validate(*it->second, member, at, depth + 1);
      }
      for (const auto& [pattern, sub] : node.pattern_properties) {
        if (std::regex_search(key, pattern.regex)) {
          covered = true;
          validate(*sub, member, at, depth + 1);
        }
      }
      if (covered || !node.additional) continue;
      if (node.additional->constant == false) {
        add(at, "unknown field " + json_quoted(key) + " (" + allowed_fields(node) + ")");
      } else {
        validate(*node.additional, member, at, depth + 1);
      }
    }
  }

  static std::string allowed_fields(const Node& node) {
    std::string list;
    for (const auto& [name, sub] : node.properties) list += (list.empty() ? "" : ", ") + name;
    for (const auto& [pattern, sub] : node.pattern_properties) {
      list += (list.empty() ? "" : ", ") + std::string("names matching ") + json_quoted(pattern.source);
    }
    return list.empty() ? "no fields allowed" : "allowed: " + list;
  }

  void validate_array(const Node& node, const json& value, const std::string& pointer, int depth) {
    const std::size_t n = value.size();
    if (node.min_items && n < *node.min_items) {
      add(pointer, "found " + std::to_string(n) + " item(s), expected at least " + std::to_string(*node.min_items));
    }
    if (node.max_items && n > *node.max_items) {
      add(pointer, "found " + std::to_string(n) + " item(s), expected at most " + std::to_string(*node.max_items));
    }
    for (std::size_t i = 0; i < n; ++i) {
      const Node* sub = i < node.prefix_items.size() ? node.prefix_items[i] : node.items;
      if (sub) validate(*sub, value[i], child_pointer(pointer, i), depth + 1);
    }
    if (node.unique_items) {
      for (std::size_t i = 1; i < n; ++i) {
        for (std::size_t j = 0; j < i; ++j) {
          if (value[i] == value[j]) {
            add(child_pointer(pointer, i), "found a duplicate of item " + std::to_string(j) +
                                               ", expected unique items");
            break;
          }
        }
      }
    }
  }

  void validate_number(const Node& node, const json& value, const std::string& pointer) {
    const double v = value.get<double>();
    if (node.minimum && v < *node.minimum) {
      add(pointer, "found " + describe_json(value, JsonWords::schema) + ", expected at least " + format_number(*node.minimum));
    }
    if (node.maximum && v > *node.maximum) {
      add(pointer, "found " + describe_json(value, JsonWords::schema) + ", expected at most " + format_number(*node.maximum));
    }
    if (node.exclusive_minimum && v <= *node.exclusive_minimum) {
      add(pointer, "found " + describe_json(value, JsonWords::schema) + ", expected more than " + format_number(*node.exclusive_minimum));
    }
    if (node.exclusive_maximum && v >= *node.exclusive_maximum) {
      add(pointer, "found " + describe_json(value, JsonWords::schema) + ", expected less than " + format_number(*node.exclusive_maximum));
    }
  }

  void validate_string(const Node& node, const json& value, const std::string& pointer) {
    const auto& s = value.get_ref<const std::string&>();
    const std::size_t len = utf8_length(s);
    if (node.min_length && len < *node.min_length) {
      add(pointer, "found " + describe_json(value, JsonWords::schema) + " of length " + std::to_string(len) + ", expected at least " +
                       std::to_string(*node.min_length) + " character(s)");
    }
    if (node.max_length && len > *node.max_length) {
      add(pointer, "found " + describe_json(value, JsonWords::schema) + " of length " + std::to_string(len) + ", expected at most " +
                       std::to_string(*node.max_length) + " character(s)");
    }
    if (node.pattern && !std::regex_search(s, node.pattern->regex)) {
      add(pointer, "found " + describe_json(value, JsonWords::schema) + ", expected a string matching " + json_quoted(node.pattern->source));
    }
  }

  // When no alternative matches, the most useful report is the errors of the one
  // alternative whose "type" fits the value; otherwise one line per alternative.
  void report_no_alternative(const char* keyword, const std::vector<const Node*>& alternatives,
                             const std::vector<std::vector<SchemaError>>& errors, const json& value,
                             const std::string& pointer) {
    std::vector<std::size_t> fitting;
    for (std::size_t i = 0; i < alternatives.size(); ++i) {
      const Node& alt = alternatives[i]->ref_target && alternatives[i]->types == 0 ? *alternatives[i]->ref_target
                                                                                   : *alternatives[i];
      if (alt.types != 0 && type_matches(alt.types, value)) fitting.push_back(i);
    }
    if (fitting.size() == 1) {
      for (const auto& e : errors[fitting.front()]) out_.push_back(e);
      return;
    }
    std::string message = "found " + describe_json(value, JsonWords::schema) + ", expected it to match " +
                          (std::string(keyword) == "oneOf" ? "exactly one" : "at least one") + " of " +
                          std::to_string(alternatives.size()) + " alternatives:";
    for (std::size_t i = 0; i < errors.size(); ++i) {
      const SchemaError& first = errors[i].front();
      message += " (" + std::to_string(i + 1) + ") " +
                 (first.pointer == pointer ? first.message : first.pointer + ": " + first.message);
      if (i + 1 < errors.size()) message += ";";
    }
    add(pointer, std::move(message));
  }

  void validate_any_of(const std::vector<const Node*>& alternatives, const json& value, const std::string& pointer,
                       int depth) {
    std::vector<std::vector<SchemaError>> errors;
    for (const Node* alt : alternatives) {
      errors.push_back(errors_of(*alt, value, pointer, depth));
      if (errors.back().empty()) return;
    }
    report_no_alternative("anyOf", alternatives, errors, value, pointer);
  }

  void validate_one_of(const std::vector<const Node*>& alternatives, const json& value, const std::string& pointer,
                       int depth) {
    std::vector<std::vector<SchemaError>> errors;
    std::vector<std::size_t> matched;
    for (std::size_t i = 0; i < alternatives.size(); ++i) {
      errors.push_back(errors_of(*alternatives[i], value, pointer, depth));
      if (errors.back().empty()) matched.push_back(i);
    }
    if (matched.empty()) {
      report_no_alternative("oneOf", alternatives, errors, value, pointer);
    } else if (matched.size() > 1) {
      add(pointer, "found " + describe_json(value, JsonWords::schema) + ", expected it to match exactly one alternative, but it matches " +
                       std::to_string(matched[0] + 1) + " and " + std::to_string(matched[1] + 1));
    }
  }

  std::vector<SchemaError>& out_;
};

}  // namespace

void validate_instance(const Node& root, const json& instance, std::vector<SchemaError>& out) {
  Validator(out).validate(root, instance, "");
}

}  // namespace aura::json::detail
