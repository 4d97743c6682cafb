// aura::json::check_structure, through parse_text: duplicate keys, size, depth and element
// limits are refused with pointer and position, never parsed (nlohmann would keep the last
// duplicate) and never a crash (100,000 levels of nesting).
#include <catch2/catch.hpp>

#include <string>

#include "aura/json/parse.hpp"
#include "aura/json/structure.hpp"

using aura::Diagnostic;
using aura::json::ParseLimits;

namespace {

std::vector<Diagnostic> problems(const std::string& text, const ParseLimits& limits = {}) {
  std::vector<Diagnostic> out;
  CHECK_FALSE(aura::json::parse_text(text, "t.json", out, limits).has_value());
  return out;
}

}  // namespace

TEST_CASE("a duplicate key is refused with its pointer and both positions", "[json][structure]") {
  const auto out = problems("{\n  \"safety_rules\": [1],\n  \"x\": 2,\n  \"safety_rules\": []\n}");
  REQUIRE(out.size() == 1);
  CHECK(out[0].to_string() ==
        "t.json:4:3: /safety_rules: duplicate key \"safety_rules\" (first at line 2, column 3), expected each key "
        "once in an object (the first would be silently replaced)");
}

TEST_CASE("duplicates are found in nested objects and arrays, escapes decoded", "[json][structure]") {
  const auto out = problems(R"({"a": [0, {"b": 1, "c": {"d~/": 1, "d~/": 2}}], "e": {"\u0066": 1, "f": 2}})");
  REQUIRE(out.size() == 2);
  CHECK(out[0].pointer == "/a/1/c/d~0~1");
  CHECK(out[0].column == 36);
  CHECK(out[1].pointer == "/e/f");
  CHECK(out[1].message.find("duplicate key \"f\"") == 0);
}

TEST_CASE("equal keys in different objects are not duplicates", "[json][structure]") {
  std::vector<Diagnostic> out;
  const auto parsed = aura::json::parse_text(R"([{"a": 1}, {"a": 2}, {"x": {"a": 3}, "a": 4}])", "t.json", out);
  REQUIRE(parsed.has_value());
  CHECK(out.empty());
  CHECK((*parsed)[2]["a"] == 4);
}

TEST_CASE("many duplicates are capped, with how many more there were", "[json][structure]") {
  std::string text = "{\"k\": 0";
  for (int i = 0; i < 30; ++i) text += ", \"k\": 0";
  text += "}";
  const auto out = problems(text);
  REQUIRE(out.size() == aura::json::kMaxReportedDuplicates + 1);
  CHECK(out.back().message == "... and 10 more duplicate keys");
}

TEST_CASE("nesting deeper than the limit is one diagnostic, not a stack overflow", "[json][structure]") {
  const std::string deep(100000, '[');
  const auto out = problems(deep + std::string(100000, ']'));
  REQUIRE(out.size() == 1);
  CHECK(out[0].message == "nested deeper than 128 levels (the limit)");
  CHECK(out[0].column == 129);

  std::vector<Diagnostic> none;
  CHECK(aura::json::parse_text(std::string(128, '[') + std::string(128, ']'), "t.json", none).has_value());
}

TEST_CASE("text over the size limit and documents over the element limit are refused", "[json][structure]") {
  ParseLimits small;
  small.max_bytes = 10;
  auto out = problems("[1, 2, 3, 4, 5]", small);
  REQUIRE(out.size() == 1);
  CHECK(out[0].message == "the text is 15 bytes, more than the limit of 10 bytes");

  ParseLimits few;
  few.max_elements = 4;
  out = problems("[1, 2, 3, 4]", few);
  REQUIRE(out.size() == 1);
  CHECK(out[0].pointer == "/3");
  CHECK(out[0].message == "more than 4 values in one document (the limit)");
}

TEST_CASE("text that is not JSON is left to the parser's own diagnostic", "[json][structure]") {
  CHECK(aura::json::check_structure("{\"a\": \"unterminated", "t.json").empty());
  CHECK(aura::json::check_structure("]]]}}", "t.json").empty());
  const auto out = problems("{\"a\": \"unterminated");
  REQUIRE(out.size() == 1);
  CHECK(out[0].message.rfind("invalid JSON: ", 0) == 0);
}

TEST_CASE("a NUL byte is refused where it is, not read as the end of the text", "[json][structure]") {
  const auto out = problems(std::string("{\"a\": 1}\n\0{\"b\": 2}", 19));
  REQUIRE(out.size() == 1);
  CHECK(out[0].line == 2);
  CHECK(out[0].column == 1);
  CHECK(out[0].message.find("a NUL byte, expected JSON text") == 0);
}
