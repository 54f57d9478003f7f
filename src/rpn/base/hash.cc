#include "rpn/base/hash.h"

#include <fmt/format.h>
#include <openssl/evp.h>

#include <array>
#include <bit>
#include <fstream>
#include <vector>

#include "rpn/base/check.h"

namespace rpn {

static_assert(std::endian::native == std::endian::little, "hashes assume a little-endian host");

void Hasher::add_bytes(const void* data, size_t n) {
  const auto* p = static_cast<const uint8_t*>(data);
  for (size_t i = 0; i < n; ++i) {
    h_ ^= p[i];
    h_ *= 0x100000001b3ull;
  }
}

std::string Hasher::hex() const { return fmt::format("{:016x}", h_); }

namespace {

// SHA-256 through OpenSSL's libcrypto (EVP interface) rather than our own loop: the digests are
// the same (they pin shards and checkpoints, docs/decisions.md RL-3, RL-5) and libcrypto's SHA
// instructions hash a GB-sized dataset several times faster.
class Sha256 {
 public:
  Sha256() : ctx_(EVP_MD_CTX_new()) {
    RPN_CHECK(ctx_ != nullptr && EVP_DigestInit_ex(ctx_, EVP_sha256(), nullptr) == 1,
              "sha256: cannot initialise libcrypto's digest");
  }
  ~Sha256() { EVP_MD_CTX_free(ctx_); }
  Sha256(const Sha256&) = delete;
  Sha256& operator=(const Sha256&) = delete;

  void update(const void* data, size_t n) {
    RPN_CHECK(EVP_DigestUpdate(ctx_, data, n) == 1, "sha256: digest update failed");
  }
  std::string finish() {
    std::array<unsigned char, 32> digest{};
    unsigned int size = 0;
    RPN_CHECK(EVP_DigestFinal_ex(ctx_, digest.data(), &size) == 1 && size == digest.size(),
              "sha256: digest final failed");
    std::string out;
    out.reserve(2 * digest.size());
    for (unsigned char b : digest) out += fmt::format("{:02x}", b);
    return out;
  }

 private:
  EVP_MD_CTX* ctx_;
};

}  // namespace

std::string sha256_hex(std::span<const uint8_t> bytes) {
  Sha256 s;
  s.update(bytes.data(), bytes.size());
  return s.finish();
}

Result<std::string> sha256_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{fmt::format("cannot open '{}' for hashing", path.string())};
  Sha256 s;
  std::vector<char> buf(size_t{1} << 20);
  while (in) {
    in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
    s.update(buf.data(), static_cast<size_t>(in.gcount()));
  }
  return s.finish();
}

}  // namespace rpn
