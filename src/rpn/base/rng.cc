#include "rpn/base/rng.h"

#include "rpn/base/hash.h"

namespace rpn {

uint64_t derive_seed(uint64_t base, std::string_view stream, uint64_t index) {
  return mix64(mix64(base) ^ mix64(fnv1a64(stream)) ^ mix64(index * 0x9E3779B97F4A7C15ull + 1));
}

uint64_t Rng::below(uint64_t n) {
  // Lemire-free simple rejection: take the largest multiple of n below 2^64.
  const uint64_t limit = UINT64_MAX - UINT64_MAX % n;
  uint64_t x = engine_();
  while (x >= limit) x = engine_();
  return x % n;
}

std::vector<int> Rng::permutation(int n) {
  std::vector<int> p(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) p[static_cast<size_t>(i)] = i;
  shuffle(p);
  return p;
}

}  // namespace rpn
