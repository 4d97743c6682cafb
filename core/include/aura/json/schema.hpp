// aura/json/schema.hpp -- validation of JSON documents against JSON Schema.
//
// Supports the subset of draft 2020-12 the project's schemas use: type (incl. arrays of
// types, "integer"), enum, const, properties, required, additionalProperties (bool or
// schema), patternProperties, propertyNames, items, prefixItems, minItems, maxItems,
// uniqueItems, minimum, maximum, exclusiveMinimum, exclusiveMaximum, minLength,
// maxLength, pattern, allOf, anyOf, oneOf, not, if/then/else, $ref to "#/$defs/..." or
// "#/definitions/...", default/description/title/$schema/$id/examples (ignored).
// An unsupported keyword in a schema is reported by compile(), never silently ignored.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace aura::json {

struct SchemaError {
  std::string pointer;  // JSON pointer into the instance
  std::string message;  // "found string \"yes\", expected boolean"
};

class Schema {
 public:
  // Throws std::invalid_argument naming the schema pointer of a malformed or unsupported
  // keyword.
  static Schema compile(const nlohmann::json& schema);

  // Every violation, in document order (empty = valid).
  std::vector<SchemaError> validate(const nlohmann::json& instance) const;

  Schema(Schema&&) noexcept;
  Schema& operator=(Schema&&) noexcept;
  ~Schema();

 private:
  struct Impl;
  explicit Schema(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace aura::json
