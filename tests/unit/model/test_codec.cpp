#include <catch2/catch.hpp>

#include <random>
#include <string>
#include <vector>

#include "aura/model/codec.hpp"

using aura::model::base64_decode;
using aura::model::base64_encode;
using aura::model::Sha256;
using aura::model::sha256_hex;

namespace {
std::string decoded_text(const std::string& text) {
  const auto bytes = base64_decode(text);
  REQUIRE(bytes.has_value());
  return std::string(bytes->begin(), bytes->end());
}
}  // namespace

TEST_CASE("base64 encodes the RFC 4648 test vectors", "[model][codec]") {
  CHECK(base64_encode(std::string_view("")) == "");
  CHECK(base64_encode(std::string_view("f")) == "Zg==");
  CHECK(base64_encode(std::string_view("fo")) == "Zm8=");
  CHECK(base64_encode(std::string_view("foo")) == "Zm9v");
  CHECK(base64_encode(std::string_view("foob")) == "Zm9vYg==");
  CHECK(base64_encode(std::string_view("fooba")) == "Zm9vYmE=");
  CHECK(base64_encode(std::string_view("foobar")) == "Zm9vYmFy");
  const std::vector<std::uint8_t> high = {0xFB, 0xFF, 0xBF};
  CHECK(base64_encode(high) == "+/+/");
}

TEST_CASE("base64 decodes the RFC 4648 test vectors", "[model][codec]") {
  CHECK(decoded_text("") == "");
  CHECK(decoded_text("Zg==") == "f");
  CHECK(decoded_text("Zm8=") == "fo");
  CHECK(decoded_text("Zm9v") == "foo");
  CHECK(decoded_text("Zm9vYg==") == "foob");
  CHECK(decoded_text("Zm9vYmE=") == "fooba");
  CHECK(decoded_text("Zm9vYmFy") == "foobar");
}

TEST_CASE("base64 decoding rejects non-canonical and malformed text", "[model][codec]") {
  CHECK_FALSE(base64_decode("Zg=").has_value());       // length not a multiple of 4
  CHECK_FALSE(base64_decode("Zg=a").has_value());      // padding in the middle
  CHECK_FALSE(base64_decode("Z===").has_value());      // too much padding
  CHECK_FALSE(base64_decode("Zm9v\nYmFy").has_value());  // whitespace
  CHECK_FALSE(base64_decode("Zm9*").has_value());      // outside the alphabet
  CHECK_FALSE(base64_decode("Zh==").has_value());      // non-zero bits after the last byte
  CHECK_FALSE(base64_decode("Zm9=Zm9v").has_value());  // padding before the last group
}

TEST_CASE("base64 round-trips random bytes of every length up to 300", "[model][codec]") {
  std::mt19937 random(7);
  for (std::size_t length = 0; length <= 300; ++length) {
    std::vector<std::uint8_t> bytes(length);
    for (auto& byte : bytes) byte = static_cast<std::uint8_t>(random());
    const std::string text = base64_encode(bytes);
    CHECK(text.size() == (length + 2) / 3 * 4);
    const auto back = base64_decode(text);
    REQUIRE(back.has_value());
    CHECK(*back == bytes);
  }
}

TEST_CASE("SHA-256 matches the FIPS 180-4 / NIST example vectors", "[model][codec]") {
  CHECK(sha256_hex("") == "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  CHECK(sha256_hex("abc") == "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  CHECK(sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq") ==
        "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  CHECK(sha256_hex("abcdefghbcdefghicdefghijdefghijkefghijklfghijklmghijklmnhijklmnoijklmnopjklmnopqklmnopqrlmnopqrsmnopqrstnopqrstu") ==
        "cf5b16a778af8380036ce59e7b0492370b249b11e8f07a51afac45037afee9d1");
  CHECK(sha256_hex(std::string(1000000, 'a')) == "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST_CASE("SHA-256 gives the same digest however the input is split", "[model][codec]") {
  std::string text;
  for (int i = 0; i < 200; ++i) text += static_cast<char>('a' + i % 26);
  const std::string whole = sha256_hex(text);
  for (std::size_t split = 0; split <= text.size(); split += 7) {
    Sha256 hash;
    hash.update(std::string_view(text).substr(0, split)).update(std::string_view(text).substr(split));
    CHECK(hash.hex_digest() == whole);
  }
  // Lengths around the 55/56/64-byte padding boundaries.
  CHECK(sha256_hex(std::string(55, 'a')) == "9f4390f8d30c2dd92ec9f095b65e2b9ae9b0a925a5258e241c9f1e910f734318");
  CHECK(sha256_hex(std::string(56, 'a')) == "b35439a4ac6f0948b6d6f9e3c6af0f5f590ce20f1bde7090ef7970686ec6738a");
  CHECK(sha256_hex(std::string(64, 'a')) == "ffe054fe7ae0cb6dc65c3af9b61d5209f439851db43d0ba5997337df154668eb");
}
