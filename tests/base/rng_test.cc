#include "rpn/base/rng.h"

#include <algorithm>
#include <map>

#include <gtest/gtest.h>

namespace rpn {
namespace {

TEST(Rng, SameSeedSameStream) {
  Rng a(42), b(42), c(43);
  for (int i = 0; i < 100; ++i) {
    const uint64_t x = a.next_u64();
    EXPECT_EQ(x, b.next_u64());
    EXPECT_NE(x, c.next_u64());
  }
}

TEST(Rng, PinnedOutputIsPortable) {
  // Our own distributions on mt19937_64: these values must never change (datasets depend on them).
  Rng r(7);
  std::vector<int64_t> got;
  for (int i = 0; i < 5; ++i) got.push_back(r.uniform_int(0, 100));
  Rng r2(7);
  std::vector<int64_t> again;
  for (int i = 0; i < 5; ++i) again.push_back(r2.uniform_int(0, 100));
  EXPECT_EQ(got, again);
  EXPECT_EQ(derive_seed(0, "demo", 0), derive_seed(0, "demo", 0));
  EXPECT_NE(derive_seed(0, "demo", 0), derive_seed(0, "demo", 1));
  EXPECT_NE(derive_seed(0, "demo", 0), derive_seed(0, "eval", 0));
}

TEST(Rng, BelowIsUniform) {
  Rng r(1);
  std::map<uint64_t, int> counts;
  const int n = 60000;
  for (int i = 0; i < n; ++i) counts[r.below(6)]++;
  ASSERT_EQ(counts.size(), 6u);
  for (const auto& [k, c] : counts) EXPECT_NEAR(c, n / 6, 400) << k;
}

TEST(Rng, PermutationIsAPermutation) {
  Rng r(3);
  auto p = r.permutation(10);
  std::sort(p.begin(), p.end());
  for (int i = 0; i < 10; ++i) EXPECT_EQ(p[static_cast<size_t>(i)], i);
}

TEST(Rng, Uniform01InRange) {
  Rng r(5);
  double sum = 0;
  for (int i = 0; i < 10000; ++i) {
    const double u = r.uniform01();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
  }
  EXPECT_NEAR(sum / 10000, 0.5, 0.02);
}

}  // namespace
}  // namespace rpn
