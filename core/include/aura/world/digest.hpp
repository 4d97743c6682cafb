// aura/world/digest.hpp -- the change digest's hash: FNV-1a, 64 bit, over a canonical byte
// encoding.
//
// FNV-1a 64 (offset basis 0xcbf29ce484222325, prime 0x100000001b3) is fixed by its
// definition, so a digest is the same on every run, build and machine (std::hash is not).
// Callers feed a canonical encoding: fields in sorted order, each string followed by a 0
// byte, integers little-endian. WorldModel::digest() documents what it feeds.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace aura::world {

class Fnv1a64 {
 public:
  static constexpr std::uint64_t kOffsetBasis = 0xcbf29ce484222325ULL;
  static constexpr std::uint64_t kPrime = 0x100000001b3ULL;

  void byte(std::uint8_t b) {
    state_ ^= b;
    state_ *= kPrime;
  }
  void bytes(std::string_view text) {
    for (char c : text) byte(static_cast<std::uint8_t>(c));
  }
  // The string then a 0 byte, so ("ab","c") and ("a","bc") differ.
  void field(std::string_view text) {
    bytes(text);
    byte(0);
  }
  void u64(std::uint64_t value) {
    for (int i = 0; i < 8; ++i) byte(static_cast<std::uint8_t>(value >> (8 * i)));
  }
  std::uint64_t value() const { return state_; }

 private:
  std::uint64_t state_ = kOffsetBasis;
};

inline std::uint64_t fnv1a64(std::string_view text) {
  Fnv1a64 hash;
  hash.bytes(text);
  return hash.value();
}

// 16 lowercase hex digits (JSON numbers cannot carry 64 bits exactly).
std::string digest_hex(std::uint64_t digest);

}  // namespace aura::world
