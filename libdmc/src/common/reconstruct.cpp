#include "reconstruct.h"

#include <cstddef>
#include <cstring>

namespace dmc {

namespace {

// W vertices at a time, the x, y and z rows of two targets at once: six
// accumulators that stay in registers while the N components stream by.
typedef float v8 __attribute__((vector_size(32)));
typedef float v16 __attribute__((vector_size(64)));

#if defined(__GNUC__)
#define DMC_INLINE inline __attribute__((always_inline))
#else
#define DMC_INLINE inline
#endif

template <typename Vec>
DMC_INLINE void load(Vec* v, const float* p) {
  std::memcpy(v, p, sizeof *v);
}

#if defined(__GNUC__) && !defined(__clang__)
// x, y, z of Width vertices to 3 Width interleaved floats with two
// two-source shuffles per output vector: scalar stores cost as much as the
// arithmetic when N is small. Data movement only; the values are unchanged.
template <uint32_t Width>
struct InterleaveMasks {
  int xy[3][Width], pz[3][Width];
  constexpr InterleaveMasks() : xy(), pz() {
    for (uint32_t k = 0; k < 3; ++k)
      for (uint32_t e = 0; e < Width; ++e) {
        uint32_t g = k * Width + e, i = g / 3, c = g % 3;
        xy[k][e] = int(c == 0 ? i : (c == 1 ? Width + i : 0));
        pz[k][e] = int(c == 2 ? Width + i : e);
      }
  }
};

template <typename Vec, uint32_t Width>
DMC_INLINE void store_interleaved(float* o, const Vec& x, const Vec& y, const Vec& z) {
  typedef int Mask __attribute__((vector_size(sizeof(Vec))));
  static constexpr InterleaveMasks<Width> m;
  for (uint32_t k = 0; k < 3; ++k) {
    Mask xy, pz;
    std::memcpy(&xy, m.xy[k], sizeof xy);
    std::memcpy(&pz, m.pz[k], sizeof pz);
    Vec v = __builtin_shuffle(__builtin_shuffle(x, y, xy), z, pz);
    std::memcpy(o + k * Width, &v, sizeof v);
  }
}
#else
template <typename Vec, uint32_t Width>
DMC_INLINE void store_interleaved(float* o, const Vec& x, const Vec& y, const Vec& z) {
  for (uint32_t i = 0; i < Width; ++i) {
    o[3 * i] = x[i];
    o[3 * i + 1] = y[i];
    o[3 * i + 2] = z[i];
  }
}
#endif

// Vertices [v0, v1) in blocks of Width (v1 - v0 a multiple of Width).
template <typename Vec, uint32_t Width>
DMC_INLINE void blocks(uint32_t v0, uint32_t v1, uint32_t V, uint32_t T, uint32_t N, const float* Ct, const float* W,
                       const float* A, float* out) {
  uint32_t t = 0;
  for (; t + 2 <= T; t += 2) {
    const float* w0 = W + size_t(3 * t) * N;
    const float* w1 = w0 + size_t(3) * N;
    for (uint32_t v = v0; v < v1; v += Width) {
      Vec x0 = Vec{} + A[3 * t], y0 = Vec{} + A[3 * t + 1], z0 = Vec{} + A[3 * t + 2];
      Vec x1 = Vec{} + A[3 * t + 3], y1 = Vec{} + A[3 * t + 4], z1 = Vec{} + A[3 * t + 5];
      const float* c = Ct + v;
      for (uint32_t j = 0; j < N; ++j, c += V) {
        Vec cj;
        load(&cj, c);
        x0 += cj * w0[j];
        y0 += cj * w0[N + j];
        z0 += cj * w0[2 * N + j];
        x1 += cj * w1[j];
        y1 += cj * w1[N + j];
        z1 += cj * w1[2 * N + j];
      }
      store_interleaved<Vec, Width>(out + (size_t(t) * V + v) * 3, x0, y0, z0);
      store_interleaved<Vec, Width>(out + (size_t(t + 1) * V + v) * 3, x1, y1, z1);
    }
  }
  for (; t < T; ++t) {
    const float* w0 = W + size_t(3 * t) * N;
    for (uint32_t v = v0; v < v1; v += Width) {
      Vec x0 = Vec{} + A[3 * t], y0 = Vec{} + A[3 * t + 1], z0 = Vec{} + A[3 * t + 2];
      const float* c = Ct + v;
      for (uint32_t j = 0; j < N; ++j, c += V) {
        Vec cj;
        load(&cj, c);
        x0 += cj * w0[j];
        y0 += cj * w0[N + j];
        z0 += cj * w0[2 * N + j];
      }
      store_interleaved<Vec, Width>(out + (size_t(t) * V + v) * 3, x0, y0, z0);
    }
  }
}

// The last vertices, one at a time, in the same order.
DMC_INLINE void tail(uint32_t v0, uint32_t V, uint32_t T, uint32_t N, const float* Ct, const float* W, const float* A,
                     float* out) {
  for (uint32_t tt = 0; tt < T; ++tt) {
    const float* wx = W + size_t(3 * tt) * N;
    for (uint32_t v = v0; v < V; ++v) {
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

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define DMC_X86_DISPATCH 1
#define DMC_MULTIVERSION __attribute__((target_clones("avx2", "default")))
#else
#define DMC_MULTIVERSION
#endif

DMC_MULTIVERSION
void kernel(uint32_t V, uint32_t T, uint32_t N, const float* Ct, const float* W, const float* A, float* out) {
  const uint32_t V8 = V & ~7u;
  blocks<v8, 8>(0, V8, V, T, N, Ct, W, A, out);
  tail(V8, V, T, N, Ct, W, A, out);
}

#if defined(DMC_X86_DISPATCH)
// Sixteen lanes where the CPU has them: twice the work per instruction, the
// same operations in the same order for every output element.
__attribute__((target("avx512f"))) void kernel512(uint32_t V, uint32_t T, uint32_t N, const float* Ct,
                                                  const float* W, const float* A, float* out) {
  const uint32_t V16 = V & ~15u, V8 = V & ~7u;
  blocks<v16, 16>(0, V16, V, T, N, Ct, W, A, out);
  blocks<v8, 8>(V16, V8, V, T, N, Ct, W, A, out);
  tail(V8, V, T, N, Ct, W, A, out);
}
#endif

}  // namespace

void reconstruct_targets(uint32_t V, uint32_t T, uint32_t N, const float* Ct, const float* W, const float* A,
                         float* out) {
#if defined(DMC_X86_DISPATCH)
  static const bool wide = __builtin_cpu_supports("avx512f");
  if (wide) return kernel512(V, T, N, Ct, W, A, out);
#endif
  kernel(V, T, N, Ct, W, A, out);
}

}  // namespace dmc
