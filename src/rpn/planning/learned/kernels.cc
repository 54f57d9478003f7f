#include "rpn/planning/learned/kernels.h"

#include <cstring>

namespace rpn::planning::learned::kernels {

// V16 values never cross a function boundary (everything below is inlined into the dispatched
// kernels), so the AVX-512 ABI note does not apply.
#pragma GCC diagnostic ignored "-Wpsabi"

namespace {

// 16 floats; GCC lowers it to one zmm (AVX-512), two ymm or four xmm registers.
typedef float V16 __attribute__((vector_size(64)));

inline __attribute__((always_inline)) V16 load(const float* p) {
  V16 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
inline __attribute__((always_inline)) void store(float* p, const V16& v) {
  std::memcpy(p, &v, sizeof v);
}

// An R x 16Q block of C: accumulators in registers over the whole K loop.
template <int R, int Q>
inline __attribute__((always_inline)) void block(int k, const float* a, int lda, const float* b,
                                                 int ldb, const float* bias, float* c, int ldc,
                                                 bool relu) {
  V16 acc[R][Q];
  for (int q = 0; q < Q; ++q) {
    const V16 b0 = bias != nullptr ? load(bias + 16 * q) : V16{};
    for (int r = 0; r < R; ++r) acc[r][q] = b0;
  }
  for (int kk = 0; kk < k; ++kk) {
    V16 bv[Q];
    for (int q = 0; q < Q; ++q) bv[q] = load(b + static_cast<long>(kk) * ldb + 16 * q);
    for (int r = 0; r < R; ++r) {
      const float av = a[static_cast<long>(r) * lda + kk];
      for (int q = 0; q < Q; ++q) acc[r][q] += av * bv[q];
    }
  }
  const V16 zero{};
  for (int r = 0; r < R; ++r) {
    for (int q = 0; q < Q; ++q) {
      V16 v = acc[r][q];
      if (relu) v = v > zero ? v : zero;
      store(c + static_cast<long>(r) * ldc + 16 * q, v);
    }
  }
}

// All rows of C for the columns [j, j + 16Q): 6-row blocks (6 x 4 vectors = 24 accumulators, plus
// 4 B vectors and a broadcast: 29 of AVX-512's 32 registers), then 4-row and 1-row blocks.
template <int Q>
inline __attribute__((always_inline)) void column_panel(int m, int k, const float* a, int lda,
                                                        const float* b, int ldb, const float* bias,
                                                        float* c, int ldc, bool relu) {
  int i = 0;
  for (; i + 6 <= m; i += 6) {
    block<6, Q>(k, a + static_cast<long>(i) * lda, lda, b, ldb, bias,
                c + static_cast<long>(i) * ldc, ldc, relu);
  }
  for (; i + 4 <= m; i += 4) {
    block<4, Q>(k, a + static_cast<long>(i) * lda, lda, b, ldb, bias,
                c + static_cast<long>(i) * ldc, ldc, relu);
  }
  for (; i < m; ++i) {
    block<1, Q>(k, a + static_cast<long>(i) * lda, lda, b, ldb, bias,
                c + static_cast<long>(i) * ldc, ldc, relu);
  }
}

}  // namespace

__attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default"))) void gemm(
    int m, int n, int k, const float* a, int lda, const float* b, int ldb, const float* bias,
    float* c, int ldc, bool relu) {
  int j = 0;
  for (; j + 64 <= n; j += 64) {
    column_panel<4>(m, k, a, lda, b + j, ldb, bias != nullptr ? bias + j : nullptr, c + j, ldc,
                    relu);
  }
  for (; j + 32 <= n; j += 32) {
    column_panel<2>(m, k, a, lda, b + j, ldb, bias != nullptr ? bias + j : nullptr, c + j, ldc,
                    relu);
  }
  for (; j + 16 <= n; j += 16) {
    column_panel<1>(m, k, a, lda, b + j, ldb, bias != nullptr ? bias + j : nullptr, c + j, ldc,
                    relu);
  }
  // Remaining columns (fewer than 16), one dot product each.
  for (; j < n; ++j) {
    for (int i = 0; i < m; ++i) {
      float s = bias != nullptr ? bias[j] : 0.0f;
      const float* ar = a + static_cast<long>(i) * lda;
      for (int kk = 0; kk < k; ++kk) s += ar[kk] * b[static_cast<long>(kk) * ldb + j];
      if (relu && !(s > 0.0f)) s = 0.0f;
      c[static_cast<long>(i) * ldc + j] = s;
    }
  }
}

__attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default"))) void gemv_acc(
    int n, int k, const float* x, const float* b, float* y) {
  for (int kk = 0; kk < k; ++kk) {
    const float xk = x[kk];
    if (xk == 0.0f) continue;
    const float* row = b + static_cast<long>(kk) * n;
    for (int j = 0; j < n; ++j) y[j] += xk * row[j];
  }
}

__attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default"))) void add(
    int n, const float* row, float* y) {
  for (int j = 0; j < n; ++j) y[j] += row[j];
}

__attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default"))) void max_into(
    int n, const float* x, float* y) {
  for (int j = 0; j < n; ++j) y[j] = x[j] > y[j] ? x[j] : y[j];
}

}  // namespace rpn::planning::learned::kernels
