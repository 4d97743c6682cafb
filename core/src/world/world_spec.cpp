// WorldSpec helpers: relation names, attribute typing from initial JSON.
#include "aura/world/world_spec.hpp"

#include <algorithm>
#include <stdexcept>

namespace aura::world {

const char* to_string(FieldType type) {
  switch (type) {
    case FieldType::boolean: return "boolean";
    case FieldType::integer: return "integer";
    case FieldType::number: return "number";
    case FieldType::string: return "string";
    case FieldType::enumeration: return "enum";
  }
  return "?";
}

const std::vector<std::string>& known_relations() {
  static const std::vector<std::string> names = {
      "above", "at", "below", "contains", "held_by", "holds", "in", "inside", "left_of",
      "near", "needed_for", "on", "part_of", "right_of", "uses"};
  return names;
}

bool is_known_relation(std::string_view relation) {
  if (relation.size() > 2 && relation.substr(0, 2) == "x-") return true;
  const auto& names = known_relations();
  return std::binary_search(names.begin(), names.end(), relation);
}

AttributeSpec attribute_from_json(const std::string& name, const nlohmann::json& initial,
                                  const std::vector<std::string>& agent_ids) {
  AttributeSpec spec;
  spec.name = name;
  if (name == "held_by") {
    spec.type.type = FieldType::enumeration;
    spec.type.values = agent_ids;
    spec.type.values.emplace_back("none");
    std::sort(spec.type.values.begin(), spec.type.values.end());
    if (!initial.is_string()) throw std::invalid_argument("attribute held_by: expected a string");
    const auto& text = initial.get_ref<const std::string&>();
    spec.initial = text == kUnknownText ? Value::unknown() : Value::string(text);
    return spec;
  }
  if (initial.is_boolean()) {
    spec.type.type = FieldType::boolean;
    spec.initial = Value::boolean(initial.get<bool>());
  } else if (initial.is_number_integer()) {
    spec.type.type = FieldType::integer;
    spec.initial = Value::integer(initial.get<std::int64_t>());
  } else if (initial.is_number()) {
    spec.type.type = FieldType::number;
    spec.initial = Value::number(initial.get<double>());
  } else if (initial.is_string()) {
    spec.type.type = FieldType::string;
    const auto& text = initial.get_ref<const std::string&>();
    spec.initial = text == kUnknownText ? Value::unknown() : Value::string(text);
  } else {
    throw std::invalid_argument("attribute " + name + ": found " + initial.type_name() +
                                ", expected a boolean, number or string");
  }
  return spec;
}

}  // namespace aura::world
