#include "reconstruct.h"

#include <cstddef>
#include <cstring>

namespace dmc {

namespace {

// Eight vertices at a time, the x, y and z rows of two targets at once: six
// accumulators that stay in registers while the N components stream by.
typedef float v8 __attribute__((vector_size(32)));

inline v8 load8(const float* p) {
  v8 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

inline void store_interleaved(float* o, const v8& x, const v8& y, const v8& z) {
  for (int i = 0; i < 8; ++i) {
    o[3 * i] = x[i];
    o[3 * i + 1] = y[i];
    o[3 * i + 2] = z[i];
  }
}

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define DMC_MULTIVERSION __attribute__((target_clones("avx2", "default")))
#else
#define DMC_MULTIVERSION
#endif

DMC_MULTIVERSION
void kernel(uint32_t V, uint32_t T, uint32_t N, const float* Ct, const float* W, const float* A, float* out) {
  const uint32_t V8 = V & ~7u;
  uint32_t t = 0;
  for (; t + 2 <= T; t += 2) {
    const float* w0 = W + size_t(3 * t) * N;
    const float* w1 = w0 + size_t(3) * N;
    for (uint32_t v = 0; v < V8; v += 8) {
      v8 x0 = v8{} + A[3 * t], y0 = v8{} + A[3 * t + 1], z0 = v8{} + A[3 * t + 2];
      v8 x1 = v8{} + A[3 * t + 3], y1 = v8{} + A[3 * t + 4], z1 = v8{} + A[3 * t + 5];
      const float* c = Ct + v;
      for (uint32_t j = 0; j < N; ++j, c += V) {
        v8 cj = load8(c);
        x0 += cj * w0[j];
        y0 += cj * w0[N + j];
        z0 += cj * w0[2 * N + j];
        x1 += cj * w1[j];
        y1 += cj * w1[N + j];
        z1 += cj * w1[2 * N + j];
      }
      store_interleaved(out + (size_t(t) * V + v) * 3, x0, y0, z0);
      store_interleaved(out + (size_t(t + 1) * V + v) * 3, x1, y1, z1);
    }
  }
  for (; t < T; ++t) {
    const float* w0 = W + size_t(3 * t) * N;
    for (uint32_t v = 0; v < V8; v += 8) {
      v8 x0 = v8{} + A[3 * t], y0 = v8{} + A[3 * t + 1], z0 = v8{} + A[3 * t + 2];
      const float* c = Ct + v;
      for (uint32_t j = 0; j < N; ++j, c += V) {
        v8 cj = load8(c);
        x0 += cj * w0[j];
        y0 += cj * w0[N + j];
        z0 += cj * w0[2 * N + j];
      }
      store_interleaved(out + (size_t(t) * V + v) * 3, x0, y0, z0);
    }
  }
  // The last V mod 8 vertices, one at a time, in the same order.
  for (uint32_t tt = 0; tt < T; ++tt) {
    const float* wx = W + size_t(3 * tt) * N;
    for (uint32_t v = V8; v < V; ++v) {
      float x = A[3 * tt], y = A[3 * tt + 1], z = A[3 * tt + 2];
      for (uint32_t j = 0; j < N; ++j) {
        float cj = Ct[size_t(j) * V + v];
        x += cj * wx[j];
        y += cj * wx[N + j];
        z += cj * wx[2 * N + j];
      }
      float* o = out + (size_t(tt) * V + v) * 3;
      o[0] = x;
      o[1] = y;
      o[2] = z;
    }
  }
}

}  // namespace

void reconstruct_targets(uint32_t V, uint32_t T, uint32_t N, const float* Ct, const float* W, const float* A,
                         float* out) {
  kernel(V, T, N, Ct, W, A, out);
}

}  // namespace dmc
