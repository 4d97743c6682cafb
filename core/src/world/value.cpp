// Value: conversions to JSON and text.
#include "aura/world/value.hpp"

#include <cstdio>

namespace aura::world {

double Value::numeric() const {
  return kind() == Kind::integer ? static_cast<double>(as_int()) : as_double();
}

nlohmann::json Value::to_json() const {
  switch (kind()) {
    case Kind::unknown: return std::string(kUnknownText);
    case Kind::boolean: return as_bool();
    case Kind::integer: return as_int();
    case Kind::number: return as_double();
    case Kind::string: return as_string();
  }
  return nullptr;
}

std::string Value::to_string() const {
  switch (kind()) {
    case Kind::unknown: return std::string(kUnknownText);
    case Kind::boolean: return as_bool() ? "true" : "false";
    case Kind::integer: return std::to_string(as_int());
    case Kind::number: {
      // 17 significant digits round-trip a double and print the same on every machine.
      char buffer[32];
      std::snprintf(buffer, sizeof buffer, "%.17g", as_double());
      return buffer;
    }
    case Kind::string: return as_string();
  }
  return {};
}

}  // namespace aura::world
