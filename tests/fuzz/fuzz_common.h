// Shared pieces of the fuzz harnesses: a check that survives NDEBUG, a
// byte reader, the CRC fix-up for builds that check it, and the small
// meshes fuzz_decode decodes against.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "common/format.h"
#include "common/stream_header.h"

#define FUZZ_CHECK(cond)                                                              \
  do {                                                                                \
    if (!(cond)) {                                                                    \
      std::fprintf(stderr, "fuzz check failed: %s (%s:%d)\n", #cond, __FILE__, __LINE__); \
      std::abort();                                                                   \
    }                                                                                 \
  } while (0)

namespace dmc {
namespace fuzz {

// Reads the input front to back; past its end every read gives 0.
class Reader {
 public:
  Reader(const uint8_t* data, size_t size) : p_(data), end_(data + size) {}
  uint8_t u8() { return p_ < end_ ? *p_++ : 0; }
  uint16_t u16() { return uint16_t(u8() | (u8() << 8)); }
  uint32_t u32() { return uint32_t(u16()) | (uint32_t(u16()) << 16); }
  int8_t i8() { return int8_t(u8()); }
  bool empty() const { return p_ >= end_; }
  size_t remaining() const { return size_t(end_ - p_); }

 private:
  const uint8_t* p_;
  const uint8_t* end_;
};

inline uint32_t le32(const uint8_t* p) {
  return uint32_t(p[0]) | (uint32_t(p[1]) << 8) | (uint32_t(p[2]) << 16) | (uint32_t(p[3]) << 24);
}
inline void put_le32(uint8_t* p, uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = uint8_t(v >> (8 * i));
}

// The fuzz build skips the stream CRC (DMC_FUZZING_SKIP_CRC); the replay
// build checks it, so the harness recomputes it there: both then decode the
// same bytes the same way.
inline void reseal(std::vector<uint8_t>& s) {
#ifndef DMC_FUZZING_SKIP_CRC
  if (s.size() >= kFixedHeaderBytes && std::memcmp(s.data(), kMagic, 4) == 0) seal_stream(s);
#else
  (void)s;
#endif
}

struct SplitMix {
  uint64_t state;
  uint32_t next() {
    uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return uint32_t((z ^ (z >> 31)) >> 16);
  }
  uint32_t below(uint32_t n) { return n ? next() % n : 0; }
};

// A triangle list of M triangles over V vertices and V base positions, both
// chosen by |seed|: grids (manifold), strips, fans, many triangles on one
// edge (non-manifold), random triangles, and grids with degenerate,
// duplicated and random triangles mixed in; positions on a grid, random,
// collinear or all equal (so the geometric predictor meets degenerate
// gates). Every index is below V (none exist for V = 0).
inline void make_mesh(uint32_t seed, uint32_t V, uint32_t M, std::vector<uint32_t>* idx,
                      std::vector<float>* base) {
  SplitMix r{seed};
  const uint32_t kind = seed & 7;
  idx->assign(size_t(M) * 3, 0);
  base->assign(size_t(V) * 3, 0.0f);
  uint32_t w = 2;
  while (w * w < V) ++w;
  auto wrap = [&](uint64_t v) { return V ? uint32_t(v % V) : 0u; };
  for (uint32_t t = 0; t < M && V > 0; ++t) {
    uint32_t a, b, c;
    uint32_t cell = (t / 2) % std::max<uint32_t>(1, (w - 1) * (w - 1));
    uint32_t x = cell % (w - 1), y = cell / (w - 1);
    uint32_t v00 = y * w + x, v10 = v00 + 1, v01 = v00 + w, v11 = v01 + 1;
    bool even = (t & 1) == 0;
    a = wrap(even ? v00 : v10);
    b = wrap(v01);
    c = wrap(even ? v10 : v11);
    switch (kind) {
      case 3:  // random
        a = r.below(V), b = r.below(V), c = r.below(V);
        break;
      case 4:  // fan around vertex 0
        a = 0, b = wrap(1 + t), c = wrap(2 + t);
        break;
      case 5: {  // grid with damage
        uint32_t k = r.below(16);
        if (k == 0) b = a;                                   // degenerate
        else if (k == 1 && t > 0) a = (*idx)[3 * (t - 1)], b = (*idx)[3 * (t - 1) + 1],
                                  c = (*idx)[3 * (t - 1) + 2];  // duplicate
        else if (k == 2) a = r.below(V), b = r.below(V), c = r.below(V);
        else if (k == 3) std::swap(a, b);                    // flipped
        break;
      }
      case 6:  // non-manifold: every triangle on edge (0, 1)
        a = 0, b = wrap(1), c = wrap(2 + t);
        if (t & 1) std::swap(a, b);
        break;
      case 7:  // strip
        a = wrap(t), b = wrap(t + 1 + (t & 1)), c = wrap(t + 2 - (t & 1));
        break;
      default:
        break;
    }
    (*idx)[3 * t] = a;
    (*idx)[3 * t + 1] = b;
    (*idx)[3 * t + 2] = c;
  }
  const uint32_t layout = (seed >> 8) & 7;
  for (uint32_t v = 0; v < V; ++v) {
    float* p = &(*base)[3 * size_t(v)];
    float gx = float(v % w), gy = float(v / w);
    switch (layout) {
      case 0:  // all at one point
        break;
      case 1:  // collinear
        p[0] = float(v);
        break;
      case 2:  // random
      case 3:
        p[0] = float(int(r.below(64)) - 32) * 0.25f;
        p[1] = float(int(r.below(64)) - 32) * 0.25f;
        p[2] = float(int(r.below(64)) - 32) * 0.25f;
        break;
      default:  // a grid, lightly bent
        p[0] = 0.1f * gx;
        p[1] = 0.02f * float(int(r.below(9)) - 4);
        p[2] = 0.1f * gy;
        break;
    }
  }
}

}  // namespace fuzz
}  // namespace dmc
