#include "reconstruct.h"

#include <cstddef>

namespace dmc {

void reconstruct_targets(uint32_t V, uint32_t T, uint32_t N, const float* C, const float* W,
                         const float* A, float* out) {
  for (uint32_t t = 0; t < T; ++t) {
    const float* wx = W + size_t(3 * t) * N;
    const float* wy = wx + N;
    const float* wz = wy + N;
    float* o = out + size_t(t) * V * 3;
    for (uint32_t v = 0; v < V; ++v) {
      const float* c = C + size_t(v) * N;
      float x = A[3 * t], y = A[3 * t + 1], z = A[3 * t + 2];
      for (uint32_t j = 0; j < N; ++j) {
        x += c[j] * wx[j];
        y += c[j] * wy[j];
        z += c[j] * wz[j];
      }
      o[3 * v] = x;
      o[3 * v + 1] = y;
      o[3 * v + 2] = z;
    }
  }
}

}  // namespace dmc
