#include "rpn/base/hash.h"

#include <gtest/gtest.h>

namespace rpn {
namespace {

TEST(Hash, Sha256KnownVectors) {
  const std::string empty;
  EXPECT_EQ(sha256_hex({reinterpret_cast<const uint8_t*>(empty.data()), 0}),
            "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  const std::string abc = "abc";
  EXPECT_EQ(sha256_hex({reinterpret_cast<const uint8_t*>(abc.data()), abc.size()}),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  const std::string two_blocks = "abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq";
  EXPECT_EQ(sha256_hex({reinterpret_cast<const uint8_t*>(two_blocks.data()), two_blocks.size()}),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
}

TEST(Hash, FnvKnownVector) {
  EXPECT_EQ(fnv1a64("a"), 0xaf63dc4c8601ec8cull);
  Hasher h;
  h.add_bytes("a", 1);
  EXPECT_EQ(h.digest(), 0xaf63dc4c8601ec8cull);
}

}  // namespace
}  // namespace rpn
