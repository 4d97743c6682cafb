// JSON Schema validation (the subset documented in aura/json/schema.hpp).
//
// compile() turns the schema document into a tree of Nodes once, checking every keyword;
// validate() walks an instance against that tree and collects every violation with the
// instance's JSON pointer and a message of the form "found X, expected Y".
#include "aura/json/schema.hpp"

#include "aura/json/diagnostic.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <map>
#include <optional>
#include <regex>
#include <set>
#include <stdexcept>
#include <string_view>
#include <utility>

namespace aura::json {
namespace {

using nlohmann::json;

// ------------------------------------------------------------------ helpers ----------

std::string escape_pointer_token(std::string_view token) {
  std::string out;
  for (char c : token) {
    if (c == '~') {
      out += "~0";
    } else if (c == '/') {
      out += "~1";
    } else {
      out += c;
    }
  }
  return out;
}

std::string child_pointer(const std::string& parent, std::string_view token) {
  return parent + "/" + escape_pointer_token(token);
}

std::string child_pointer(const std::string& parent, std::size_t index) {
  return parent + "/" + std::to_string(index);
}

std::string json_quoted(std::string_view s) { return json(std::string(s)).dump(); }

std::string render_literal(const json& value) {
  std::string s = value.dump();
  if (s.size() > 60) s = s.substr(0, 57) + "...";
  return s;
}

std::string format_number(double v) {
  if (std::isfinite(v) && v == std::floor(v) && std::fabs(v) < 1e15) {
    return std::to_string(static_cast<long long>(v));
  }
  return json(v).dump();
}

// Number of Unicode code points in a UTF-8 string (what minLength/maxLength count).
std::size_t utf8_length(const std::string& s) {
  std::size_t n = 0;
  for (unsigned char c : s) {
    if ((c & 0xC0) != 0x80) ++n;
  }
  return n;
}

enum TypeBit : unsigned {
  kNull = 1u << 0,
  kBoolean = 1u << 1,
  kObject = 1u << 2,
  kArray = 1u << 3,
  kNumber = 1u << 4,
  kString = 1u << 5,
  kInteger = 1u << 6,
};

// In declaration order for messages.
const std::pair<const char*, unsigned> kTypeNames[] = {
    {"null", kNull},     {"boolean", kBoolean}, {"object", kObject}, {"array", kArray},
    {"number", kNumber}, {"string", kString},   {"integer", kInteger},
};

bool is_integral(const json& v) {
  if (v.is_number_integer() || v.is_number_unsigned()) return true;
  if (v.is_number_float()) {
    const double d = v.get<double>();
    return std::isfinite(d) && d == std::floor(d);
  }
  return false;
}

bool type_matches(unsigned mask, const json& v) {
  switch (v.type()) {
    case json::value_t::null:
      return mask & kNull;
    case json::value_t::boolean:
      return mask & kBoolean;
    case json::value_t::object:
      return mask & kObject;
    case json::value_t::array:
      return mask & kArray;
    case json::value_t::string:
      return mask & kString;
    case json::value_t::number_integer:
    case json::value_t::number_unsigned:
    case json::value_t::number_float:
      return (mask & kNumber) || ((mask & kInteger) && is_integral(v));
    default:
      return false;
  }
}

std::string describe_types(unsigned mask) {
  std::vector<std::string> names;
  for (const auto& [name, bit] : kTypeNames) {
    if (mask & bit) names.emplace_back(name);
  }
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i > 0) out += (i + 1 == names.size()) ? " or " : ", ";
    out += names[i];
  }
  return out;
}

// ------------------------------------------------------------------ compiled tree ----

struct Node;

struct Pattern {
  std::string source;
  std::regex regex;
};

struct Node {
  std::string schema_pointer;
  std::optional<bool> constant;  // boolean schema: true accepts all, false rejects all

  unsigned types = 0;  // 0 = no "type" keyword
  std::optional<std::vector<json>> enum_values;
  std::optional<json> const_value;

  std::map<std::string, const Node*> properties;
  std::vector<std::string> required;
  const Node* additional = nullptr;  // additionalProperties as a schema
  std::vector<std::pair<Pattern, const Node*>> pattern_properties;
  const Node* property_names = nullptr;

  const Node* items = nullptr;
  std::vector<const Node*> prefix_items;
  std::optional<std::size_t> min_items, max_items;
  bool unique_items = false;

  std::optional<double> minimum, maximum, exclusive_minimum, exclusive_maximum;
  std::optional<std::size_t> min_length, max_length;
  std::optional<Pattern> pattern;

  std::vector<const Node*> all_of, any_of, one_of;
  const Node* not_schema = nullptr;
  const Node* if_schema = nullptr;
  const Node* then_schema = nullptr;
  const Node* else_schema = nullptr;

  std::string ref;            // "$ref" text, resolved into ref_target after compile
  const Node* ref_target = nullptr;
};

class Compiler {
 public:
  explicit Compiler(const json& root) : root_(root) {}

  const Node* compile_root() {
    const Node* root = compile(root_, "");
    // Resolving a $ref may compile new subtrees that hold further $refs.
    while (!pending_refs_.empty()) {
      Node* node = pending_refs_.front();
      pending_refs_.pop_front();
      node->ref_target = resolve(node->ref, node->schema_pointer);
    }
    return root;
  }

  std::deque<Node> take_nodes() { return std::move(nodes_); }

 private:
  [[noreturn]] static void fail(const std::string& pointer, const std::string& what) {
    throw std::invalid_argument("schema " + (pointer.empty() ? std::string("(root)") : pointer) +
                                ": " + what);
  }

  const Node* resolve(const std::string& ref, const std::string& at) {
    if (ref.rfind("#/$defs/", 0) != 0 && ref.rfind("#/definitions/", 0) != 0) {
      fail(child_pointer(at, "$ref"), "unsupported $ref " + json_quoted(ref) +
                                          " (only \"#/$defs/...\" and \"#/definitions/...\")");
    }
    const std::string pointer = ref.substr(1);
    if (auto it = by_pointer_.find(pointer); it != by_pointer_.end()) return it->second;
    json::json_pointer jp;
    try {
      jp = json::json_pointer(pointer);
    } catch (const json::exception&) {
      fail(child_pointer(at, "$ref"), "malformed $ref " + json_quoted(ref));
    }
    if (!root_.contains(jp)) fail(child_pointer(at, "$ref"), "$ref " + json_quoted(ref) + " points nowhere");
    return compile(root_.at(jp), pointer);
  }

  static std::size_t non_negative(const json& v, const std::string& pointer) {
    if (!is_integral(v) || v.get<double>() < 0) {
      fail(pointer, "found " + describe_json(v, JsonWords::schema) + ", expected a non-negative integer");
    }
    return v.get<std::size_t>();
  }

  static double number(const json& v, const std::string& pointer) {
    if (!v.is_number()) fail(pointer, "found " + describe_json(v, JsonWords::schema) + ", expected number");
    return v.get<double>();
  }

  static Pattern regex(const json& v, const std::string& pointer) {
    if (!v.is_string()) fail(pointer, "found " + describe_json(v, JsonWords::schema) + ", expected a regular expression string");
    const auto& source = v.get_ref<const std::string&>();
    try {
      return Pattern{source, std::regex(source, std::regex::ECMAScript)};
    } catch (const std::regex_error& e) {
      fail(pointer, "invalid regular expression " + json_quoted(source) + ": " + e.what());
    }
  }

  static unsigned type_bit(const json& v, const std::string& pointer) {
    if (v.is_string()) {
      for (const auto& [name, bit] : kTypeNames) {
        if (v.get_ref<const std::string&>() == name) return bit;
      }
    }
    fail(pointer, "found " + describe_json(v, JsonWords::schema) +
                      ", expected a type name (null, boolean, object, array, number, string, "
                      "integer)");
  }

  std::vector<const Node*> schema_list(const json& v, const std::string& pointer) {
    if (!v.is_array() || v.empty()) fail(pointer, "found " + describe_json(v, JsonWords::schema) + ", expected a non-empty array of schemas");
    std::vector<const Node*> out;
    for (std::size_t i = 0; i < v.size(); ++i) out.push_back(compile(v[i], child_pointer(pointer, i)));
    return out;
  }

  const Node* compile(const json& schema, const std::string& pointer) {
    if (auto it = by_pointer_.find(pointer); it != by_pointer_.end()) return it->second;
    Node& node = nodes_.emplace_back();
    node.schema_pointer = pointer;
    by_pointer_[pointer] = &node;

    if (schema.is_boolean()) {
      node.constant = schema.get<bool>();
      return &node;
    }
    if (!schema.is_object()) fail(pointer, "found " + describe_json(schema, JsonWords::schema) + ", expected a schema (object or boolean)");

    for (const auto& [key, v] : schema.items()) {
      const std::string at = child_pointer(pointer, key);
      if (key == "type") {
        if (v.is_array()) {
          if (v.empty()) fail(at, "found an empty array, expected at least one type");
          for (std::size_t i = 0; i < v.size(); ++i) node.types |= type_bit(v[i], child_pointer(at, i));
        } else {
          node.types = type_bit(v, at);
        }
      } else if (key == "enum") {
        if (!v.is_array() || v.empty()) fail(at, "found " + describe_json(v, JsonWords::schema) + ", expected a non-empty array");
        node.enum_values = v.get<std::vector<json>>();
      } else if (key == "const") {
        node.const_value = v;
      } else if (key == "properties") {
        if (!v.is_object()) fail(at, "found " + describe_json(v, JsonWords::schema) + ", expected object");
        for (const auto& [name, sub] : v.items()) node.properties[name] = compile(sub, child_pointer(at, name));
      } else if (key == "required") {
        if (!v.is_array()) fail(at, "found " + describe_json(v, JsonWords::schema) + ", expected array of strings");
        for (std::size_t i = 0; i < v.size(); ++i) {
          if (!v[i].is_string()) fail(child_pointer(at, i), "found " + describe_json(v[i], JsonWords::schema) + ", expected string");
          node.required.push_back(v[i].get<std::string>());
        }
      } else if (key == "additionalProperties") {
        node.additional = compile(v, at);
      } else if (key == "patternProperties") {
        if (!v.is_object()) fail(at, "found " + describe_json(v, JsonWords::schema) + ", expected object");
        for (const auto& [source, sub] : v.items()) {
          const std::string sub_at = child_pointer(at, source);
          node.pattern_properties.emplace_back(regex(json(source), sub_at), compile(sub, sub_at));
        }
      } else if (key == "propertyNames") {
        node.property_names = compile(v, at);
      } else if (key == "items") {
        node.items = compile(v, at);
      } else if (key == "prefixItems") {
        node.prefix_items = schema_list(v, at);
      } else if (key == "minItems") {
        node.min_items = non_negative(v, at);
      } else if (key == "maxItems") {
        node.max_items = non_negative(v, at);
      } else if (key == "uniqueItems") {
        if (!v.is_boolean()) fail(at, "found " + describe_json(v, JsonWords::schema) + ", expected boolean");
        node.unique_items = v.get<bool>();
      } else if (key == "minimum") {
        node.minimum = number(v, at);
      } else if (key == "maximum") {
        node.maximum = number(v, at);
      } else if (key == "exclusiveMinimum") {
        node.exclusive_minimum = number(v, at);
      } else if (key == "exclusiveMaximum") {
        node.exclusive_maximum = number(v, at);
      } else if (key == "minLength") {
        node.min_length = non_negative(v, at);
      } else if (key == "maxLength") {
        node.max_length = non_negative(v, at);
      } else if (key == "pattern") {
        node.pattern = regex(v, at);
      } else if (key == "allOf") {
        node.all_of = schema_list(v, at);
      } else if (key == "anyOf") {
        node.any_of = schema_list(v, at);
      } else if (key == "oneOf") {
        node.one_of = schema_list(v, at);
      } else if (key == "not") {
        node.not_schema = compile(v, at);
      } else if (key == "if") {
        node.if_schema = compile(v, at);
      } else if (key == "then") {
        node.then_schema = compile(v, at);
      } else if (key == "else") {
        node.else_schema = compile(v, at);
      } else if (key == "$ref") {
        if (!v.is_string()) fail(at, "found " + describe_json(v, JsonWords::schema) + ", expected string");
        node.ref = v.get<std::string>();
        pending_refs_.push_back(&node);
      } else if (key == "$defs" || key == "definitions") {
        if (!v.is_object()) fail(at, "found " + describe_json(v, JsonWords::schema) + ", expected object");
        for (const auto& [name, sub] : v.items()) compile(sub, child_pointer(at, name));
      } else if (key == "default" || key == "description" || key == "title" || key == "$schema" ||
                 key == "$id" || key == "examples" || key == "$comment") {
        // Annotations: no effect on validation.
      } else {
        fail(at, "unsupported keyword " + json_quoted(key));
      }
    }
    return &node;
  }

  const json& root_;
  std::deque<Node> nodes_;
  std::map<std::string, const Node*> by_pointer_;
  std::deque<Node*> pending_refs_;
};

// ------------------------------------------------------------------ validation -------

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

struct Schema::Impl {
  std::deque<Node> nodes;
  const Node* root = nullptr;
};

Schema::Schema(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Schema::Schema(Schema&&) noexcept = default;
Schema& Schema::operator=(Schema&&) noexcept = default;
Schema::~Schema() = default;

Schema Schema::compile(const nlohmann::json& schema) {
  Compiler compiler(schema);
  const Node* root = compiler.compile_root();
  auto impl = std::make_unique<Impl>();
  impl->nodes = compiler.take_nodes();  // std::deque move keeps element addresses
  impl->root = root;
  return Schema(std::move(impl));
}

std::vector<SchemaError> Schema::validate(const nlohmann::json& instance) const {
  std::vector<SchemaError> errors;
  Validator(errors).validate(*impl_->root, instance, "");
  return errors;
}

}  // namespace aura::json
