// aura/world/value.hpp -- one typed value of the world model.
//
// A Value is unknown, a boolean, an integer, a number or a string. "Unknown" is a value in
// its own right (an object whose location nobody has seen yet), never an absence: every
// field of the model always holds a Value. In JSON (patches, snapshots) unknown is written
// as the string "unknown"; reading the string "unknown" into any field yields Value::unknown().
// Enumerations, locations and step statuses are strings checked against their field's set.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <variant>

#include <nlohmann/json.hpp>

namespace aura::world {

struct Unknown {
  friend bool operator==(Unknown, Unknown) { return true; }
};

class Value {
 public:
  enum class Kind : std::uint8_t { unknown, boolean, integer, number, string };

  Value() = default;  // unknown
  static Value unknown() { return Value(); }
  static Value boolean(bool b) { return Value(Storage(b)); }
  static Value integer(std::int64_t i) { return Value(Storage(i)); }
  static Value number(double d) { return Value(Storage(d)); }
  static Value string(std::string s) { return Value(Storage(std::move(s))); }

  Kind kind() const { return static_cast<Kind>(storage_.index()); }
  bool is_unknown() const { return kind() == Kind::unknown; }
  bool as_bool() const { return std::get<bool>(storage_); }
  std::int64_t as_int() const { return std::get<std::int64_t>(storage_); }
  double as_double() const { return std::get<double>(storage_); }
  const std::string& as_string() const { return std::get<std::string>(storage_); }
  // Integer or number as double (for comparisons); only valid when is_numeric().
  bool is_numeric() const { return kind() == Kind::integer || kind() == Kind::number; }
  double numeric() const;

  // Exact equality: same kind and same payload (integer 2 != number 2.0 here; expression
  // comparisons use numeric() for mixed numbers).
  friend bool operator==(const Value&, const Value&) = default;

  nlohmann::json to_json() const;
  // "unknown", "true", "42", "0.5", or the string itself.
  std::string to_string() const;

 private:
  using Storage = std::variant<Unknown, bool, std::int64_t, double, std::string>;
  explicit Value(Storage s) : storage_(std::move(s)) {}
  Storage storage_;
};

inline constexpr std::string_view kUnknownText = "unknown";

}  // namespace aura::world
