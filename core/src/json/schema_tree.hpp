// schema_tree.hpp -- internal to the json area: the compiled form of a JSON Schema.
//
// schema_compile.cpp turns a schema document into a tree of Nodes (refusing every keyword
// outside the subset documented in aura/json/schema.hpp); schema_validate.cpp walks an
// instance against that tree; schema_text.cpp holds the pointer, type and message helpers
// both use. Nodes live in a std::deque so their addresses stay put while the tree grows and
// when it is moved into the Schema.
#pragma once

#include <cstddef>
#include <deque>
#include <map>
#include <optional>
#include <regex>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "aura/json/pointer.hpp"
#include "aura/json/schema.hpp"

namespace aura::json::detail {

// ------------------------------------------------------------------ helpers ----------

using json::child_pointer;  // aura/json/pointer.hpp
std::string json_quoted(std::string_view s);
std::string render_literal(const nlohmann::json& value);  // at most 60 characters
std::string format_number(double v);
std::size_t utf8_length(const std::string& s);  // code points, what minLength counts

enum TypeBit : unsigned {
  kNull = 1u << 0,
  kBoolean = 1u << 1,
  kObject = 1u << 2,
  kArray = 1u << 3,
  kNumber = 1u << 4,
  kString = 1u << 5,
  kInteger = 1u << 6,
};

// The bit of a type name ("integer"), nothing if `name` names no type.
std::optional<unsigned> type_bit_of(std::string_view name);
bool is_integral(const nlohmann::json& v);  // 1 and 1.0 are integers, 1.5 is not
bool type_matches(unsigned mask, const nlohmann::json& v);
std::string describe_types(unsigned mask);  // "integer or null"

// ------------------------------------------------------------------ compiled tree ----

struct Pattern {
  std::string source;
  std::regex regex;
};

struct Node {
  std::string schema_pointer;
  std::optional<bool> constant;  // boolean schema: true accepts all, false rejects all

  unsigned types = 0;  // 0 = no "type" keyword
  std::optional<std::vector<nlohmann::json>> enum_values;
  std::optional<nlohmann::json> const_value;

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

  std::string ref;  // "$ref" text, resolved into ref_target after compile
  const Node* ref_target = nullptr;
};

struct CompiledSchema {
  std::deque<Node> nodes;
  const Node* root = nullptr;
};

// Throws std::invalid_argument "schema <pointer>: <what>" (schema_compile.cpp).
CompiledSchema compile_schema(const nlohmann::json& schema);

// Appends every violation of `instance` against `root` to `out` (schema_validate.cpp).
void validate_instance(const Node& root, const nlohmann::json& instance, std::vector<SchemaError>& out);

}  // namespace aura::json::detail
