// aura/json/schema.hpp -- validation of JSON documents against JSON Schema.
//
// Supports a subset of draft 2020-12 (docs/schemas.md lists it, with the conformance
// figures against the official JSON Schema Test Suite): type (incl. arrays of types,
// "integer"), enum, const, properties, required, additionalProperties (bool or schema),
// patternProperties, propertyNames, prefixItems, items (one schema), minItems, maxItems,
// uniqueItems, minimum, maximum, exclusiveMinimum, exclusiveMaximum, minLength, maxLength,
// pattern, allOf, anyOf, oneOf, not, if/then/else, $ref to "#" or any JSON pointer in the
// same document (applied together with its siblings), $defs, definitions; no effect:
// default/description/title/examples/$comment, and $schema (2020-12 only) / $id at the root.
// compile() refuses every other keyword, "items" as an array, remote $refs, $id/$schema
// below the root and $ref cycles that never descend into the instance: never ignored.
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
  // Throws std::invalid_argument "schema <pointer>: <what>" naming the schema pointer of a
  // malformed or unsupported keyword.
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
