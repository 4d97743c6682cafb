#include <catch2/catch.hpp>

#include <stdexcept>
#include <string>
#include <vector>

#include "aura/json/schema.hpp"

using aura::json::Schema;
using aura::json::SchemaError;
using nlohmann::json;

namespace {

std::vector<SchemaError> check(const json& schema, const json& instance) {
  return Schema::compile(schema).validate(instance);
}

// "pointer: message" lines, to compare whole reports at once.
std::vector<std::string> lines(const std::vector<SchemaError>& errors) {
  std::vector<std::string> out;
  for (const auto& e : errors) out.push_back(e.pointer + ": " + e.message);
  return out;
}

std::string compile_error(const json& schema) {
  try {
    (void)Schema::compile(schema);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(compiled)";
}

const json kPerson = json::parse(R"({
  "type": "object",
  "properties": {
    "id": {"type": "string", "minLength": 1, "pattern": "^[a-z_]+$"},
    "enabled": {"type": "boolean"},
    "age": {"type": "integer", "minimum": 0, "maximum": 150},
    "score": {"type": "number", "exclusiveMinimum": 0, "exclusiveMaximum": 1},
    "colour_mode": {"enum": ["rgb", "gray"]},
    "tags": {"type": "array", "items": {"type": "string"}, "minItems": 1, "maxItems": 3,
             "uniqueItems": true}
  },
  "required": ["id"],
  "additionalProperties": false
})");

}  // namespace

TEST_CASE("schema: a valid document has no errors") {
  CHECK(check(kPerson, json::parse(R"({"id": "ann", "enabled": true, "age": 30, "score": 0.5,
                                       "colour_mode": "rgb", "tags": ["a", "b"]})"))
            .empty());
}

TEST_CASE("schema: type mismatch names what was found and what was expected") {
  CHECK(lines(check(kPerson, json::parse(R"({"id": "ann", "enabled": "yes"})"))) ==
        std::vector<std::string>{"/enabled: found string \"yes\", expected boolean"});
  CHECK(lines(check(kPerson, json::parse(R"({"id": "ann", "age": 2.5})"))) ==
        std::vector<std::string>{"/age: found number 2.5, expected integer"});
  CHECK(lines(check(kPerson, json::parse("[1]"))) == std::vector<std::string>{": found array, expected object"});
  CHECK(lines(check(json::parse(R"({"type": ["string", "null"]})"), 3)) ==
        std::vector<std::string>{": found integer 3, expected null or string"});
}

TEST_CASE("schema: integers written as 1.0 are integers") {
  CHECK(check(json::parse(R"({"type": "integer"})"), json::parse("4.0")).empty());
  CHECK(check(json::parse(R"({"type": "number"})"), 4).empty());
}

TEST_CASE("schema: unknown fields list the allowed ones") {
  CHECK(lines(check(kPerson, json::parse(R"({"id": "ann", "colour": "red"})"))) ==
        std::vector<std::string>{
            "/colour: unknown field \"colour\" (allowed: age, colour_mode, enabled, id, score, tags)"});
}

TEST_CASE("schema: missing required fields are reported at the object") {
  CHECK(lines(check(kPerson, json::object())) == std::vector<std::string>{": missing required field \"id\""});
}

TEST_CASE("schema: every violation is reported, in document order") {
  auto errors = lines(check(kPerson, json::parse(R"({"age": -1, "colour_mode": "cmyk", "id": "",
                                                      "score": 1, "tags": ["x", "x", "y", "z"]})")));
  CHECK(errors == std::vector<std::string>{
                      "/age: found integer -1, expected at least 0",
                      "/colour_mode: found string \"cmyk\", expected one of \"rgb\", \"gray\"",
                      "/id: found string \"\" of length 0, expected at least 1 character(s)",
                      "/id: found string \"\", expected a string matching \"^[a-z_]+$\"",
                      "/score: found integer 1, expected less than 1",
                      "/tags: found 4 item(s), expected at most 3",
                      "/tags/1: found a duplicate of item 0, expected unique items",
                  });
}

TEST_CASE("schema: nested pointers are escaped") {
  const json schema = json::parse(R"({"type": "object", "additionalProperties": {"type": "integer"}})");
  CHECK(lines(check(schema, json::parse(R"({"a/b": 1, "c~d": "x"})"))) ==
        std::vector<std::string>{"/c~0d: found string \"x\", expected integer"});
}

TEST_CASE("schema: const, prefixItems, patternProperties, propertyNames") {
  CHECK(lines(check(json::parse(R"({"const": "v1"})"), "v2")) ==
        std::vector<std::string>{": found string \"v2\", expected \"v1\""});
  const json pair = json::parse(R"({"type": "array", "prefixItems": [{"type": "string"}, {"type": "number"}],
                                    "items": false})");
  CHECK(check(pair, json::parse(R"(["a", 1])")).empty());
  CHECK(lines(check(pair, json::parse(R"(["a", 1, 2])"))) ==
        std::vector<std::string>{"/2: found integer 2, expected nothing here (schema is false)"});
  const json pp = json::parse(R"({"type": "object", "patternProperties": {"^x-": true},
                                  "properties": {"a": {"type": "integer"}}, "additionalProperties": false})");
  CHECK(check(pp, json::parse(R"({"a": 1, "x-note": "free"})")).empty());
  CHECK(lines(check(pp, json::parse(R"({"b": 1})"))) ==
        std::vector<std::string>{"/b: unknown field \"b\" (allowed: a, names matching \"^x-\")"});
  const json names = json::parse(R"({"type": "object", "propertyNames": {"pattern": "^[a-z]+$"}})");
  CHECK(lines(check(names, json::parse(R"({"Bad": 1})"))) ==
        std::vector<std::string>{
            "/Bad: invalid field name \"Bad\": found string \"Bad\", expected a string matching \"^[a-z]+$\""});
}

TEST_CASE("schema: anyOf reports the alternative whose type fits") {
  const json schema = json::parse(R"({"anyOf": [{"type": "string"},
      {"type": "object", "properties": {"n": {"type": "integer"}}, "required": ["n"]}]})");
  CHECK(check(schema, "text").empty());
  CHECK(check(schema, json::parse(R"({"n": 2})")).empty());
  CHECK(lines(check(schema, json::parse(R"({"n": "two"})"))) ==
        std::vector<std::string>{"/n: found string \"two\", expected integer"});
  CHECK(lines(check(schema, true)) ==
        std::vector<std::string>{": found boolean true, expected it to match at least one of 2 alternatives: "
                                 "(1) found boolean true, expected string; (2) found boolean true, expected object"});
}

TEST_CASE("schema: oneOf refuses several matches") {
  const json schema = json::parse(R"({"oneOf": [{"type": "number"}, {"type": "integer"}]})");
  CHECK(check(schema, 1.5).empty());
  CHECK(lines(check(schema, 2)) ==
        std::vector<std::string>{
            ": found integer 2, expected it to match exactly one alternative, but it matches 1 and 2"});
}

TEST_CASE("schema: allOf, not, if/then/else") {
  const json schema = json::parse(R"({
    "allOf": [{"type": "object"}, {"required": ["kind"]}],
    "not": {"required": ["forbidden"]},
    "if": {"properties": {"kind": {"const": "timer"}}},
    "then": {"required": ["every_s"]},
    "else": {"required": ["on"]}})");
  CHECK(check(schema, json::parse(R"({"kind": "timer", "every_s": 1})")).empty());
  CHECK(check(schema, json::parse(R"({"kind": "event", "on": "x"})")).empty());
  CHECK(lines(check(schema, json::parse(R"({"kind": "timer"})"))) ==
        std::vector<std::string>{": missing required field \"every_s\""});
  CHECK(lines(check(schema, json::parse(R"({"kind": "event", "on": 1, "forbidden": 1})"))) ==
        std::vector<std::string>{": found object, expected it not to match the schema at /not"});
}

TEST_CASE("schema: $ref to $defs and definitions, including recursion") {
  const json schema = json::parse(R"({
    "$defs": {"node": {"type": "object", "properties": {"children": {"type": "array",
                                                         "items": {"$ref": "#/$defs/node"}},
                                                         "id": {"$ref": "#/definitions/id"}},
                       "additionalProperties": false}},
    "definitions": {"id": {"type": "string"}},
    "$ref": "#/$defs/node"})");
  CHECK(check(schema, json::parse(R"({"id": "a", "children": [{"id": "b", "children": []}]})")).empty());
  CHECK(lines(check(schema, json::parse(R"({"children": [{"id": 7}]})"))) ==
        std::vector<std::string>{"/children/0/id: found integer 7, expected string"});
}

TEST_CASE("schema: a $ref cycle that never descends into the instance is refused at compile") {
  CHECK(compile_error(json::parse(R"({"$defs": {"a": {"$ref": "#/$defs/a"}}, "$ref": "#/$defs/a"})")) ==
        "schema /$defs/a: $ref cycle that never descends into the instance (through /$defs/a)");
  CHECK(compile_error(json::parse(R"({"anyOf": [{"$ref": "#/$defs/b"}], "$defs": {"b": {"not": {"$ref": "#"}}}})"))
            .find("$ref cycle that never descends into the instance") != std::string::npos);
  // Recursion through a property descends, so it ends with the instance.
  CHECK(check(json::parse(R"({"properties": {"next": {"$ref": "#"}}, "required": ["v"]})"),
              json::parse(R"({"v": 1, "next": {"v": 2, "next": {}}})")).size() == 1);
}

TEST_CASE("schema: $ref to the root and to any JSON pointer in the document, escaped and percent-encoded") {
  const json schema = json::parse(R"({
    "definitions": {"tilde~field": {"type": "integer"}, "slash/field": {"type": "string"},
                    "percent%field": {"type": "boolean"}},
    "properties": {"a": {"$ref": "#/definitions/tilde~0field"}, "b": {"$ref": "#/definitions/slash~1field"},
                   "c": {"$ref": "#/definitions/percent%25field"}, "d": {"$ref": "#/properties/a"},
                   "self": {"$ref": "#"}}})");
  CHECK(check(schema, json::parse(R"({"a": 1, "b": "x", "c": true, "d": 2, "self": {"a": 3}})")).empty());
  CHECK(lines(check(schema, json::parse(R"({"self": {"d": "no"}})"))) ==
        std::vector<std::string>{"/self/d: found string \"no\", expected integer"});
}

TEST_CASE("schema: long strings are cut in messages, lengths count code points") {
  const std::string long_text(100, 'a');
  auto errors = lines(check(json::parse(R"({"type": "integer"})"), long_text));
  REQUIRE(errors.size() == 1);
  CHECK(errors[0] == ": found string \"" + std::string(60, 'a') + "\"..., expected integer");
  CHECK(check(json::parse(R"({"maxLength": 2})"), "\xc3\xa9\xc3\xa9").empty());  // "éé"
  CHECK(check(json::parse(R"({"maxLength": 1e30, "minItems": 2.0})"), "abc").empty());  // counts written as floats
}

TEST_CASE("schema: compile rejects malformed and unsupported keywords with their pointer") {
  CHECK(compile_error(json::parse(R"({"properties": {"a": {"type": "strin"}}})")) ==
        "schema /properties/a/type: found string \"strin\", expected a type name (null, boolean, object, "
        "array, number, string, integer)");
  CHECK(compile_error(json::parse(R"({"format": "uri"})")) ==
        "schema /format: unsupported keyword \"format\" (outside the supported subset)");
  CHECK(compile_error(json::parse(R"({"properties": {"a": {"items": {"contains": {}}}}})")) ==
        "schema /properties/a/items/contains: unsupported keyword \"contains\" (outside the supported subset)");
  CHECK(compile_error(json::parse(R"({"$ref": "other.json#/x"})")) ==
        "schema /$ref: unsupported $ref \"other.json#/x\" (only references into this document, \"#\" or "
        "\"#/json/pointer\"; remote references, $id and $anchor targets are outside the supported subset)");
  CHECK(compile_error(json::parse(R"({"items": [{}]})")).rfind(
            "schema /items: found an array, expected a schema: \"items\" as an array is the draft-7 tuple form", 0) == 0);
  CHECK(compile_error(json::parse(R"({"$schema": "http://json-schema.org/draft-07/schema#"})")) ==
        "schema /$schema: found \"http://json-schema.org/draft-07/schema#\", expected "
        "\"https://json-schema.org/draft/2020-12/schema\" (the validator implements draft 2020-12; other drafts "
        "differ in meaning)");
  CHECK(compile_error(json::parse(R"({"$defs": {"x": {"$id": "x.json"}}})")) ==
        "schema /$defs/x/$id: \"$id\" below the root (an embedded schema resource) is outside the supported subset");
  CHECK(compile_error(json::parse(R"({"$ref": "#/$defs/missing"})")) ==
        "schema /$ref: $ref \"#/$defs/missing\" points nowhere");
  CHECK(compile_error(json::parse(R"({"pattern": "(["})")).rfind("schema /pattern: invalid regular expression", 0) ==
        0);
  CHECK(compile_error(json::parse(R"({"minItems": -1})")) ==
        "schema /minItems: found integer -1, expected a non-negative integer");
  CHECK(compile_error(json::parse("42")) == "schema (root): found integer 42, expected a schema (object or boolean)");
  CHECK(compile_error(json::parse(R"({"title": "t", "description": "d", "default": 1, "$comment": "c", "examples": [1],
                                          "$id": "https://example.org/s.json",
                                          "$schema": "https://json-schema.org/draft/2020-12/schema"})")) ==
        "(compiled)");
}

TEST_CASE("schema: a moved schema still validates") {
  Schema a = Schema::compile(kPerson);
  Schema b = std::move(a);
  CHECK(lines(b.validate(json::object())) == std::vector<std::string>{": missing required field \"id\""});
}
