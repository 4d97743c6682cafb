// JSON Schema compilation: the schema document into a tree of Nodes (schema_tree.hpp).
//
// Every keyword goes through one table (keyword_table); a keyword that is not in it is
// refused with its schema pointer, never ignored. $refs are resolved once the tree is
// built, and a $ref cycle that never descends into the instance is refused (validating
// against it could never finish).
#include <functional>
#include <limits>
#include <stdexcept>

#include "aura/json/diagnostic.hpp"
#include "schema_tree.hpp"

namespace aura::json::detail {
namespace {

using nlohmann::json;

constexpr int kMaxSchemaDepth = 128;  // nested subschemas, well past any real schema
constexpr std::string_view kMetaSchema = "https://json-schema.org/draft/2020-12/schema";

[[noreturn]] void fail(const std::string& pointer, const std::string& what) {
  std::string message = "schema ";
  message += pointer.empty() ? std::string("(root)") : pointer;
  message += ": ";
  message += what;
  throw std::invalid_argument(message);
}

[[noreturn]] void expected(const json& v, const std::string& pointer, const std::string& what) {
  std::string message = "found ";
  message += describe_json(v, JsonWords::schema);
  message += ", expected ";
  message += what;
  fail(pointer, message);
}

std::size_t non_negative(const json& v, const std::string& pointer) {
  if (!is_integral(v) || v.get<double>() < 0) expected(v, pointer, "a non-negative integer");
  if (v.is_number_float() && v.get<double>() >= 1e19) return std::numeric_limits<std::size_t>::max();  // 1e30: no bound
  return v.get<std::size_t>();
}

double number(const json& v, const std::string& pointer) {
  if (!v.is_number()) expected(v, pointer, "number");
  return v.get<double>();
}

Pattern regex(const json& v, const std::string& pointer) {
  if (!v.is_string()) expected(v, pointer, "a regular expression string");
  const auto& source = v.get_ref<const std::string&>();
  try {
    return Pattern{source, std::regex(source, std::regex::ECMAScript)};
  } catch (const std::regex_error& e) {
    fail(pointer, "invalid regular expression " + json_quoted(source) + ": " + e.what());
  }
}

unsigned type_bit(const json& v, const std::string& pointer) {
  if (v.is_string()) {
    if (auto bit = type_bit_of(v.get_ref<const std::string&>())) return *bit;
  }
  expected(v, pointer, "a type name (null, boolean, object, array, number, string, integer)");
}

unsigned type_mask(const json& v, const std::string& pointer) {
  if (!v.is_array()) return type_bit(v, pointer);
  if (v.empty()) fail(pointer, "found an empty array, expected at least one type");
  unsigned mask = 0;
  for (std::size_t i = 0; i < v.size(); ++i) mask |= type_bit(v[i], child_pointer(pointer, i));
  return mask;
}

void expect_object(const json& v, const std::string& pointer) {
  if (!v.is_object()) expected(v, pointer, "object");
}

// "%25" -> "%" in a URI fragment; a malformed escape is refused.
std::string percent_decode(const std::string& text, const std::string& pointer) {
  std::string out;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] != '%') {
      out += text[i];
      continue;
    }
    const auto hex = [&](std::size_t at) -> int {
      if (at >= text.size()) return -1;
      const char c = text[at];
      if (c >= '0' && c <= '9') return c - '0';
      if (c >= 'a' && c <= 'f') return c - 'a' + 10;
      if (c >= 'A' && c <= 'F') return c - 'A' + 10;
      return -1;
    };
    const int hi = hex(i + 1), lo = hex(i + 2);
    if (hi < 0 || lo < 0) fail(pointer, "malformed percent escape in $ref " + json_quoted(text));
    out += static_cast<char>(hi * 16 + lo);
    i += 2;
  }
  return out;
}

class Compiler;
using Handler = std::function<void(Compiler&, Node&, const json&, const std::string&)>;
const std::map<std::string_view, Handler>& keyword_table();

class Compiler {
 public:
  explicit Compiler(const json& root) : root_(root) {}

  CompiledSchema run() {
    CompiledSchema out;
    out.root = compile(root_, "");
    // Resolving a $ref may compile new subtrees that hold further $refs.
    while (!pending_refs_.empty()) {
      Node* node = pending_refs_.front();
      pending_refs_.pop_front();
      node->ref_target = resolve(node->ref, node->schema_pointer);
    }
    refuse_idle_cycles();
    out.nodes = std::move(nodes_);  // std::deque move keeps element addresses
    return out;
  }

  const Node* compile(const json& schema, const std::string& pointer) {
    if (auto it = by_pointer_.find(pointer); it != by_pointer_.end()) return it->second;
    if (depth_ >= kMaxSchemaDepth) fail(pointer, "schema nested deeper than " + std::to_string(kMaxSchemaDepth) + " levels");
    Node& node = nodes_.emplace_back();
    node.schema_pointer = pointer;
    by_pointer_[pointer] = &node;
    if (schema.is_boolean()) {
      node.constant = schema.get<bool>();
      return &node;
    }
    if (!schema.is_object()) expected(schema, pointer, "a schema (object or boolean)");
    ++depth_;
    for (const auto& [key, v] : schema.items()) {
      const std::string at = child_pointer(pointer, key);
      const auto& table = keyword_table();
      auto it = table.find(key);
      if (it == table.end()) fail(at, "unsupported keyword " + json_quoted(key) + " (outside the supported subset)");
      it->second(*this, node, v, at);
    }
    --depth_;
    return &node;
  }

  std::vector<const Node*> schema_list(const json& v, const std::string& pointer) {
    if (!v.is_array() || v.empty()) expected(v, pointer, "a non-empty array of schemas");
    std::vector<const Node*> out;
    for (std::size_t i = 0; i < v.size(); ++i) out.push_back(compile(v[i], child_pointer(pointer, i)));
    return out;
  }

  std::map<std::string, const Node*> schema_map(const json& v, const std::string& pointer) {
    expect_object(v, pointer);
    std::map<std::string, const Node*> out;
    for (const auto& [name, sub] : v.items()) out[name] = compile(sub, child_pointer(pointer, name));
    return out;
  }

  void defer_ref(Node& node) { pending_refs_.push_back(&node); }

 private:
  const Node* resolve(const std::string& ref, const std::string& at) {
    const std::string ref_at = child_pointer(at, "$ref");
    if (ref.empty() || ref[0] != '#' || (ref.size() > 1 && ref[1] != '/')) {
      fail(ref_at, "unsupported $ref " + json_quoted(ref) +
                       " (only references into this document, \"#\" or \"#/json/pointer\"; remote references, "
                       "$id and $anchor targets are outside the supported subset)");
    }
    json::json_pointer jp;
    bool found = false;
    try {
      jp = json::json_pointer(percent_decode(ref.substr(1), ref_at));
      found = root_.contains(jp);
    } catch (const json::exception&) {
      fail(ref_at, "malformed $ref " + json_quoted(ref));
    }
    if (!found) fail(ref_at, "$ref " + json_quoted(ref) + " points nowhere");
    return compile(root_.at(jp), jp.to_string());
  }

  // A cycle through $ref, allOf, anyOf, oneOf, not, if, then or else returns to the same
  // schema at the same instance location, so validation would never end. Iterative DFS.
  void refuse_idle_cycles() const {
    enum class Mark { none, open, done };
    std::map<const Node*, Mark> marks;
    for (const Node& start : nodes_) {
      if (marks[&start] != Mark::none) continue;
      std::vector<std::pair<const Node*, std::vector<const Node*>>> stack;
      const auto push = [&](const Node* n) {
        marks[n] = Mark::open;
        stack.emplace_back(n, same_instance_children(*n));
      };
      push(&start);
      while (!stack.empty()) {
        auto& [node, todo] = stack.back();
        if (todo.empty()) {
          marks[node] = Mark::done;
          stack.pop_back();
          continue;
        }
        const Node* next = todo.back();
        todo.pop_back();
        if (marks[next] == Mark::open) {
          fail(node->schema_pointer, "$ref cycle that never descends into the instance (through " +
                                         (next->schema_pointer.empty() ? "(root)" : next->schema_pointer) + ")");
        }
        if (marks[next] == Mark::none) push(next);
      }
    }
  }

  static std::vector<const Node*> same_instance_children(const Node& n) {
    std::vector<const Node*> out(n.all_of.begin(), n.all_of.end());
    out.insert(out.end(), n.any_of.begin(), n.any_of.end());
    out.insert(out.end(), n.one_of.begin(), n.one_of.end());
    for (const Node* sub : {n.ref_target, n.not_schema, n.if_schema, n.then_schema, n.else_schema}) {
      if (sub) out.push_back(sub);
    }
    return out;
  }

  const json& root_;
  std::deque<Node> nodes_;
  std::map<std::string, const Node*> by_pointer_;
  std::deque<Node*> pending_refs_;
  int depth_ = 0;
};

// ------------------------------------------------------------------ keywords ---------

void compile_items(Compiler& c, Node& n, const json& v, const std::string& at) {
  if (v.is_array()) {
    fail(at, "found an array, expected a schema: \"items\" as an array is the draft-7 tuple form, outside the "
             "supported subset (write \"prefixItems\" for the positions and \"items\" for the rest)");
  }
  n.items = c.compile(v, at);
}

void compile_required(Compiler&, Node& n, const json& v, const std::string& at) {
  if (!v.is_array()) expected(v, at, "array of strings");
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!v[i].is_string()) expected(v[i], child_pointer(at, i), "string");
    n.required.push_back(v[i].get<std::string>());
  }
}

void compile_pattern_properties(Compiler& c, Node& n, const json& v, const std::string& at) {
  expect_object(v, at);
  for (const auto& [source, sub] : v.items()) {
    const std::string sub_at = child_pointer(at, source);
    n.pattern_properties.emplace_back(regex(json(source), sub_at), c.compile(sub, sub_at));
  }
}

void compile_ref(Compiler& c, Node& n, const json& v, const std::string& at) {
  if (!v.is_string()) expected(v, at, "string");
  n.ref = v.get<std::string>();
  c.defer_ref(n);
}

// "$schema" and "$id" say where a schema resource starts; only the document may be one.
void compile_resource_keyword(Node& n, const json& v, const std::string& at, std::string_view key) {
  if (!n.schema_pointer.empty()) {
    fail(at, json_quoted(key) + " below the root (an embedded schema resource) is outside the supported subset");
  }
  if (!v.is_string()) expected(v, at, "string");
  const auto& s = v.get_ref<const std::string&>();
  if (key == "$schema" && s != kMetaSchema && s != std::string(kMetaSchema) + "#") {
    fail(at, "found " + json_quoted(s) + ", expected " + json_quoted(kMetaSchema) +
                 " (the validator implements draft 2020-12; other drafts differ in meaning)");
  }
}

template <auto Member>
Handler subschema() {
  return [](Compiler& c, Node& n, const json& v, const std::string& at) { n.*Member = c.compile(v, at); };
}

template <auto Member>
Handler subschema_list() {
  return [](Compiler& c, Node& n, const json& v, const std::string& at) { n.*Member = c.schema_list(v, at); };
}

template <auto Member>
Handler count() {
  return [](Compiler&, Node& n, const json& v, const std::string& at) { n.*Member = non_negative(v, at); };
}

template <auto Member>
Handler bound() {
  return [](Compiler&, Node& n, const json& v, const std::string& at) { n.*Member = number(v, at); };
}

void ignore(Compiler&, Node&, const json&, const std::string&) {}  // annotations

const std::map<std::string_view, Handler>& keyword_table() {
  using C = Compiler;
  using S = const std::string;
  static const std::map<std::string_view, Handler> table = {
      {"type", [](C&, Node& n, const json& v, S& at) { n.types = type_mask(v, at); }},
      {"enum", [](C&, Node& n, const json& v, S& at) {
         if (!v.is_array() || v.empty()) expected(v, at, "a non-empty array");
         n.enum_values = v.get<std::vector<json>>();
       }},
      {"const", [](C&, Node& n, const json& v, S&) { n.const_value = v; }},
      {"properties", [](C& c, Node& n, const json& v, S& at) { n.properties = c.schema_map(v, at); }},
      {"required", compile_required},
      {"additionalProperties", subschema<&Node::additional>()},
      {"patternProperties", compile_pattern_properties},
      {"propertyNames", subschema<&Node::property_names>()},
      {"items", compile_items},
      {"prefixItems", subschema_list<&Node::prefix_items>()},
      {"minItems", count<&Node::min_items>()},
      {"maxItems", count<&Node::max_items>()},
      {"uniqueItems", [](C&, Node& n, const json& v, S& at) {
         if (!v.is_boolean()) expected(v, at, "boolean");
         n.unique_items = v.get<bool>();
       }},
      {"minimum", bound<&Node::minimum>()},
      {"maximum", bound<&Node::maximum>()},
      {"exclusiveMinimum", bound<&Node::exclusive_minimum>()},
      {"exclusiveMaximum", bound<&Node::exclusive_maximum>()},
      {"minLength", count<&Node::min_length>()},
      {"maxLength", count<&Node::max_length>()},
      {"pattern", [](C&, Node& n, const json& v, S& at) { n.pattern = regex(v, at); }},
      {"allOf", subschema_list<&Node::all_of>()},
      {"anyOf", subschema_list<&Node::any_of>()},
      {"oneOf", subschema_list<&Node::one_of>()},
      {"not", subschema<&Node::not_schema>()},
      {"if", subschema<&Node::if_schema>()},
      {"then", subschema<&Node::then_schema>()},
      {"else", subschema<&Node::else_schema>()},
      {"$ref", compile_ref},
      {"$defs", [](C& c, Node&, const json& v, S& at) { (void)c.schema_map(v, at); }},
      {"definitions", [](C& c, Node&, const json& v, S& at) { (void)c.schema_map(v, at); }},
      {"$schema", [](C&, Node& n, const json& v, S& at) { compile_resource_keyword(n, v, at, "$schema"); }},
      {"$id", [](C&, Node& n, const json& v, S& at) { compile_resource_keyword(n, v, at, "$id"); }},
      {"default", ignore},
      {"description", ignore},
      {"title", ignore},
      {"examples", ignore},
      {"$comment", ignore},
  };
  return table;
}

}  // namespace

CompiledSchema compile_schema(const json& schema) { return Compiler(schema).run(); }

}  // namespace aura::json::detail
