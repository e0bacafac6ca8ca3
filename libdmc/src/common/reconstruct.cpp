#include "reconstruct.h"

#include <cstddef>
#include <cstring>

namespace dmc {

namespace {

// Sixteen vertices at a time, the x, y and z rows of two targets at once.
typedef float v8 __attribute__((vector_size(32)));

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

// Sixteen vertices' x, y, z (two vectors each) to 48 interleaved floats,
// or the first |valid| vertices of them.
DMC_INLINE void store_block(float* o, const v8& xa, const v8& ya, const v8& za, const v8& xb, const v8& yb,
                            const v8& zb, uint32_t valid) {
  if (valid == kFeatureBlock) {
    store_interleaved<v8, 8>(o, xa, ya, za);
    store_interleaved<v8, 8>(o + 24, xb, yb, zb);
    return;
  }
  float tmp[3 * kFeatureBlock];
  store_interleaved<v8, 8>(tmp, xa, ya, za);
  store_interleaved<v8, 8>(tmp + 24, xb, yb, zb);
  std::memcpy(o, tmp, size_t(valid) * 3 * sizeof(float));
}

// One block of 16 vertices against the targets [t0, t1): two vectors of
// eight lanes per axis, two targets at once, so twelve accumulators stay in
// registers while the N components stream by from the block's features
// (contiguous, in L1) and the basis rows (the caller keeps them in cache).
// Only |valid| vertices of the block are stored.
DMC_INLINE void block16(const float* Cb, uint32_t t0, uint32_t t1, uint32_t V, uint32_t N, const float* W,
                        const float* A, float* out, uint32_t v, uint32_t valid) {
  uint32_t t = t0;
  for (; t + 2 <= t1; t += 2) {
    const float* w0 = W + size_t(3 * t) * N;
    const float* w1 = w0 + size_t(3) * N;
    v8 x0a = v8{} + A[3 * t], y0a = v8{} + A[3 * t + 1], z0a = v8{} + A[3 * t + 2];
    v8 x1a = v8{} + A[3 * t + 3], y1a = v8{} + A[3 * t + 4], z1a = v8{} + A[3 * t + 5];
    v8 x0b = x0a, y0b = y0a, z0b = z0a, x1b = x1a, y1b = y1a, z1b = z1a;
    const float* c = Cb;
    for (uint32_t j = 0; j < N; ++j, c += kFeatureBlock) {
      v8 ca, cb;
      load(&ca, c);
      load(&cb, c + 8);
      const float a0 = w0[j], b0 = w0[N + j], d0 = w0[2 * N + j];
      const float a1 = w1[j], b1 = w1[N + j], d1 = w1[2 * N + j];
      x0a += ca * a0;
      x0b += cb * a0;
      y0a += ca * b0;
      y0b += cb * b0;
      z0a += ca * d0;
      z0b += cb * d0;
      x1a += ca * a1;
      x1b += cb * a1;
      y1a += ca * b1;
      y1b += cb * b1;
      z1a += ca * d1;
      z1b += cb * d1;
    }
    store_block(out + (size_t(t) * V + v) * 3, x0a, y0a, z0a, x0b, y0b, z0b, valid);
    store_block(out + (size_t(t + 1) * V + v) * 3, x1a, y1a, z1a, x1b, y1b, z1b, valid);
  }
  for (; t < t1; ++t) {
    const float* w0 = W + size_t(3 * t) * N;
    v8 x0a = v8{} + A[3 * t], y0a = v8{} + A[3 * t + 1], z0a = v8{} + A[3 * t + 2];
    v8 x0b = x0a, y0b = y0a, z0b = z0a;
    const float* c = Cb;
    for (uint32_t j = 0; j < N; ++j, c += kFeatureBlock) {
      v8 ca, cb;
      load(&ca, c);
      load(&cb, c + 8);
      x0a += ca * w0[j];
      x0b += cb * w0[j];
      y0a += ca * w0[N + j];
      y0b += cb * w0[N + j];
      z0a += ca * w0[2 * N + j];
      z0b += cb * w0[2 * N + j];
    }
    store_block(out + (size_t(t) * V + v) * 3, x0a, y0a, z0a, x0b, y0b, z0b, valid);
  }
}

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define DMC_X86_DISPATCH 1
#define DMC_MULTIVERSION __attribute__((target_clones("avx2", "default")))
#else
#define DMC_MULTIVERSION
#endif

// Targets in groups whose basis rows fit in L1 beside a feature block; all
// vertex blocks for one group, so the features stream once per group.
DMC_MULTIVERSION
void kernel(uint32_t V, uint32_t T, uint32_t N, const float* packed, const float* W, const float* A, float* out) {
  const uint32_t rows_in_l1 = N ? uint32_t(16384 / (12 * N)) : T;
  const uint32_t group = rows_in_l1 < 2 ? 2 : (rows_in_l1 > T ? T : rows_in_l1 & ~1u);
  for (uint32_t t0 = 0; t0 < T; t0 += group) {
    const uint32_t t1 = t0 + group < T ? t0 + group : T;
    for (uint32_t v = 0; v < V; v += kFeatureBlock) {
      const uint32_t valid = V - v < kFeatureBlock ? V - v : kFeatureBlock;
      block16(packed + size_t(v) * N, t0, t1, V, N, W, A, out, v, valid);
    }
  }
}

}  // namespace

void pack_features(uint32_t V, uint32_t N, const int32_t* features, float* packed) {
  for (uint32_t v0 = 0; v0 < V; v0 += kFeatureBlock) {
    float* b = packed + size_t(v0) * N;
    const uint32_t valid = V - v0 < kFeatureBlock ? V - v0 : kFeatureBlock;
    for (uint32_t j = 0; j < N; ++j)
      for (uint32_t i = 0; i < kFeatureBlock; ++i)
        b[size_t(j) * kFeatureBlock + i] = i < valid ? float(features[size_t(v0 + i) * N + j]) : 0.0f;
  }
}

void reconstruct_targets(uint32_t V, uint32_t T, uint32_t N, const float* packed, const float* W, const float* A,
                         float* out) {
  kernel(V, T, N, packed, W, A, out);
}

}  // namespace dmc
