// aura/model/codec.hpp -- base64 (RFC 4648, standard alphabet, padded) and SHA-256 (FIPS 180-4).
//
// Both are small, dependency-free implementations used to build image data URLs and the
// record/replay cache keys. Pure functions; safe from any thread.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace aura::model {

std::string base64_encode(std::span<const std::uint8_t> bytes);
std::string base64_encode(std::string_view bytes);

// Strict decoding: the length must be a multiple of 4, padding only at the end, no
// whitespace, no characters outside the alphabet. std::nullopt on any violation.
std::optional<std::vector<std::uint8_t>> base64_decode(std::string_view text);

// Incremental SHA-256. update() any number of times, then digest() once.
class Sha256 {
 public:
  Sha256();
  Sha256& update(std::span<const std::uint8_t> bytes);
  Sha256& update(std::string_view bytes);
  std::array<std::uint8_t, 32> digest();  // finishes the hash; the object is reset after
  std::string hex_digest();               // lowercase hex of digest()

 private:
  void compress(const std::uint8_t* block);
  std::array<std::uint32_t, 8> state_{};
  std::array<std::uint8_t, 64> buffer_{};
  std::size_t buffered_ = 0;
  std::uint64_t total_bytes_ = 0;
};

std::string sha256_hex(std::string_view bytes);

}  // namespace aura::model
