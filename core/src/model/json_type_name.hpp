// Internal to aura_model: how request and response errors name a JSON value's type.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

namespace aura::model::detail {

// "null", "a boolean", "a string", "a number", "an array", "an object".
inline std::string type_name(const nlohmann::json& value) {
  switch (value.type()) {
    case nlohmann::json::value_t::null: return "null";
    case nlohmann::json::value_t::boolean: return "a boolean";
    case nlohmann::json::value_t::string: return "a string";
    case nlohmann::json::value_t::number_integer:
    case nlohmann::json::value_t::number_unsigned:
    case nlohmann::json::value_t::number_float: return "a number";
    case nlohmann::json::value_t::array: return "an array";
    case nlohmann::json::value_t::object: return "an object";
    default: return "an unsupported value";
  }
}

}  // namespace aura::model::detail
