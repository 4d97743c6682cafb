#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include "aura/json/pointer.hpp"

using aura::json::child_pointer;
using aura::json::pointer_token;

TEST_CASE("pointer tokens escape ~ before / (RFC 6901)") {
  CHECK(pointer_token("plain") == "plain");
  CHECK(pointer_token("a/b") == "a~1b");
  CHECK(pointer_token("m~n") == "m~0n");
  CHECK(pointer_token("~/") == "~0~1");
  CHECK(pointer_token("") == "");
}

TEST_CASE("a child pointer resolves to the member it names") {
  const nlohmann::json doc = {{"a/b", {{"~x", {10, 20, 30}}}}};
  const std::string p = child_pointer(child_pointer(child_pointer("", "a/b"), "~x"), std::size_t{2});
  CHECK(p == "/a~1b/~0x/2");
  CHECK(doc.at(nlohmann::json::json_pointer(p)) == 30);
}
