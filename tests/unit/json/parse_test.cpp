// aura::json::parse_text: syntax errors and overflowing numbers both become a Diagnostic
// with file, line and column; neither escapes as an exception of another type.
#include <catch2/catch.hpp>

#include "aura/json/parse.hpp"

using aura::Diagnostic;

TEST_CASE("valid text parses into the document", "[json][parse]") {
  std::vector<Diagnostic> out;
  const auto parsed = aura::json::parse_text("{\"a\": [1, 2]}", "a.json", out);
  REQUIRE(parsed.has_value());
  CHECK((*parsed)["a"][1] == 2);
  CHECK(out.empty());
}

TEST_CASE("a syntax error names file, line and column", "[json][parse]") {
  std::vector<Diagnostic> out;
  CHECK_FALSE(aura::json::parse_text("{\n  \"a\": 1,\n  }", "b.json", out).has_value());
  REQUIRE(out.size() == 1);
  CHECK(out[0].file == "b.json");
  CHECK(out[0].line == 3);
  CHECK(out[0].column == 3);
  CHECK(out[0].message.rfind("invalid JSON: ", 0) == 0);
  CHECK(out[0].message.find("[json.exception") == std::string::npos);
}

TEST_CASE("a number that overflows a double is located and explained", "[json][parse]") {
  std::vector<Diagnostic> out;
  CHECK_FALSE(aura::json::parse_text("{\"a\": 1,\n \"b\": 4e4444}", "c.json", out).has_value());
  REQUIRE(out.size() == 1);
  CHECK(out[0].to_string() == "c.json:2:7: invalid JSON: number overflow parsing '4e4444', expected a finite number");
}

TEST_CASE("the throwing form carries the same diagnostic", "[json][parse]") {
  try {
    (void)aura::json::parse_text_or_throw<nlohmann::ordered_json>("[1e999]", "d.json");
    FAIL("no error");
  } catch (const aura::DiagnosticError& e) {
    REQUIRE(e.diagnostics().size() == 1);
    CHECK(e.diagnostics()[0].line == 1);
    CHECK(e.diagnostics()[0].column == 2);
  }
}
