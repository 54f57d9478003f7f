#pragma once
// Seeded randomness. Every consumer owns an Rng seeded from (seed, stream, index) through
// derive_seed; there is no global RNG and no std::random_device. The distributions are our own,
// written on std::mt19937_64, because the standard fixes the engine output but not the
// distribution algorithms: the same seed gives the same numbers with any standard library.

#include <cstdint>
#include <random>
#include <span>
#include <utility>
#include <vector>

namespace rpn {

// SplitMix64 finaliser: a bijective 64-bit mix.
constexpr uint64_t mix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// A seed for the index-th item of a named stream ("demo", "eval", ...) under a base seed.
// Independent of how work is split across workers.
uint64_t derive_seed(uint64_t base, std::string_view stream, uint64_t index);

class Rng {
 public:
  explicit Rng(uint64_t seed) : engine_(mix64(seed)) {}

  uint64_t next_u64() { return engine_(); }
  // Uniform integer in [0, n). Precondition: n > 0. Unbiased (rejection sampling).
  uint64_t below(uint64_t n);
  // Uniform integer in [lo, hi). Precondition: lo < hi.
  int64_t uniform_int(int64_t lo, int64_t hi) {
    return lo + static_cast<int64_t>(below(static_cast<uint64_t>(hi - lo)));
  }
  // Uniform double in [0, 1) with 53 random bits.
  double uniform01() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform01(); }
  // True with probability p.
  bool bernoulli(double p) { return uniform01() < p; }
  // Fisher-Yates shuffle.
  template <typename T>
  void shuffle(std::span<T> items) {
    for (size_t i = items.size(); i > 1; --i) std::swap(items[i - 1], items[below(i)]);
  }
  template <typename T>
  void shuffle(std::vector<T>& items) {
    shuffle(std::span<T>(items));
  }
  // A uniformly random permutation of 0..n-1.
  std::vector<int> permutation(int n);

 private:
  std::mt19937_64 engine_;
};

}  // namespace rpn
