// support::parse_or_throw and friends: a bad text is one sdk::Error naming the plugin, what
// was read and where, never an nlohmann exception.
#include <catch2/catch.hpp>

#include <string>
#include <vector>

#include "auraplug/support/json.hpp"

using Catch::StartsWith;
using Catch::Contains;
using aura::support::parse_object_or_throw;
using aura::support::parse_or_throw;

namespace {

aura::sdk::Error error_of(void (*call)()) {
  try {
    call();
  } catch (const aura::sdk::Error& e) {
    return e;
  }
  FAIL("no sdk::Error");
  return aura::sdk::Error(AURA_OK, "");
}

}  // namespace

TEST_CASE("a JSON text parses to its document", "[plugins][support][json]") {
  CHECK(parse_or_throw(R"({"a": [1, 2]})", "gesture", "config")["a"][1] == 2);
  CHECK(parse_or_throw("3", "gesture", "config") == 3);
  CHECK(parse_object_or_throw("{}", "gesture", "config").is_object());
}

TEST_CASE("bad syntax names the plugin, the text and the line and column", "[plugins][support][json]") {
  const auto e = error_of([] { (void)parse_or_throw("{\n  \"a\": ,\n}", "gesture", "config"); });
  CHECK(e.status() == AURA_INVALID_ARGUMENT);
  CHECK_THAT(e.what(), StartsWith("gesture: config is not JSON: 2:"));
}

TEST_CASE("a number that overflows a double is an error, not a crash", "[plugins][support][json]") {
  const auto e = error_of([] { (void)parse_or_throw(R"({"a": 1e999})", "replay", "an event"); });
  CHECK(e.status() == AURA_INVALID_ARGUMENT);
  CHECK_THAT(e.what(), StartsWith("replay: an event is not JSON: 1:"));
}

TEST_CASE("a document that must be an object says what it found", "[plugins][support][json]") {
  const auto e = error_of([] { (void)parse_object_or_throw("[1]", "hybrid_bt", "the world snapshot"); });
  CHECK(e.status() == AURA_INVALID_ARGUMENT);
  CHECK(std::string(e.what()) == "hybrid_bt: the world snapshot: found array, expected a JSON object");
}

TEST_CASE("prefixed puts the plugin before every diagnostic", "[plugins][support][json]") {
  const aura::DiagnosticError error(std::vector<aura::Diagnostic>{
      {"a.json", "/x", 0, 0, "found 1, expected a string"}, {"b.json", "", 3, 4, "missing"}});
  const std::string text = aura::support::prefixed("replay", error);
  CHECK_THAT(text, StartsWith("replay: a.json: /x: found 1"));
  CHECK_THAT(text, Contains("\nreplay: b.json:3:4: missing"));
}
