#pragma once
// Dense float kernels of the plain-C++ image-model evaluator (image_net.h): a register-blocked
// matrix product and an axpy-form matrix-vector product. Each is compiled for AVX-512, AVX2 and
// baseline x86-64 and picked at load time (GCC target_clones), so a machine without AVX-512 runs
// the same arithmetic more slowly. Results depend only on the operands and the machine, never on
// what was computed before (no batching across calls), which is what makes cached features
// exact.

namespace rpn::planning::learned::kernels {

// C (M x N, row stride ldc) = A (M x K, row stride lda) * B (K x N, row stride ldb) + bias (N),
// then max(0, .) when relu. bias may be null (zero).
void gemm(int m, int n, int k, const float* a, int lda, const float* b, int ldb, const float* bias,
          float* c, int ldc, bool relu);

// y (N) += sum over k of x[k] * B[k] (B is K x N row-major), skipping x[k] == 0 (ReLU outputs
// are sparse).
void gemv_acc(int n, int k, const float* x, const float* b, float* y);

// y (N) += row (N).
void add(int n, const float* row, float* y);

// y (N) = max(y, x) elementwise.
void max_into(int n, const float* x, float* y);

}  // namespace rpn::planning::learned::kernels
