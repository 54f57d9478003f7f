#pragma once
// Hashing: a fast 64-bit FNV-1a for determinism pins, SHA-256 for provenance of files.
//
// FNV-1a stays hand-written on purpose: it is a few lines, constexpr (names hash at compile
// time), and its values are pinned by determinism tests, so it must never change with a library
// version. SHA-256 comes from libcrypto (hash.cc).

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>

#include "rpn/base/result.h"

namespace rpn {

constexpr uint64_t kFnvOffset = 0xcbf29ce484222325ull;

constexpr uint64_t fnv1a64(std::string_view s, uint64_t h = kFnvOffset) {
  for (char c : s) {
    h ^= static_cast<uint8_t>(c);
    h *= 0x100000001b3ull;
  }
  return h;
}

// Streaming FNV-1a over bytes; add() values in a fixed byte order (little-endian host assumed and
// checked at compile time in hash.cc).
class Hasher {
 public:
  void add_bytes(const void* data, size_t n);
  template <typename T>
  void add(const T& v) {
    add_bytes(&v, sizeof(T));
  }
  void add(std::string_view s) {
    add<uint64_t>(s.size());
    add_bytes(s.data(), s.size());
  }
  template <typename T>
  void add_span(std::span<const T> v) {
    add<uint64_t>(v.size());
    add_bytes(v.data(), v.size_bytes());
  }
  uint64_t digest() const { return h_; }
  std::string hex() const;

 private:
  uint64_t h_ = kFnvOffset;
};

std::string sha256_hex(std::span<const uint8_t> bytes);
// SHA-256 of a file's contents, as 64 hex characters.
Result<std::string> sha256_file(const std::filesystem::path& path);

}  // namespace rpn
