// Context modelling of feature-vector residuals (spec/bitstream.md,
// "Residuals"). Models are shared by all PCA components of a group and
// indexed by an expected magnitude, so small meshes learn as fast as large
// ones: the expectation mixes the component's running mean, the residuals of
// the same component at the gate's three known vertices (hard regions of a
// mesh are contiguous) and the previous component's residual at this vertex
// rescaled to this component (prediction failures are correlated across
// components). The sign is coded in the context of the sign of
// r1 + r2 - r3 at the gate vertices: residuals are spatially correlated.
#pragma once

#include <cstdint>

#include "int_coder.h"

namespace dmc {

constexpr int kComponentGroups = 3;
inline int component_group(uint32_t j) { return j < 4 ? 0 : (j < 16 ? 1 : 2); }

struct ResidualModels {
  IntModel magnitude[kComponentGroups][kMagnitudeBuckets];
  BitModel sign[kComponentGroups][3];
  BitModel reference;  // a gate-less vertex names a reference vertex
};

// Per-component adaptive state, V-independent: N running means.
struct ResidualState {
  uint32_t* mean;  // N, in 1/16 units, starting at 16
};

// A vertex with no known neighbour (a new component's first vertex, an
// isolated vertex) may name an already decoded reference vertex to be
// predicted from: one adaptive flag, then the index in reference_bits(V)
// equiprobable bits.
inline int reference_bits(uint32_t vertex_count) {
  int n = 0;
  while (n < 32 && (uint64_t(1) << n) < vertex_count) ++n;
  return n;
}

// Walks the N components of one gate-predicted vertex, giving the model and
// sign context of each and absorbing its residual. r1, r2, r3 are the stored
// residuals of the gate's vertices (zero for vertices reached without a gate).
class ResidualContexts {
 public:
  ResidualContexts(ResidualModels& m, uint32_t* mean, uint32_t n) : m_(m), mean_(mean), n_(n) {}

  void begin() { previous_scaled_ = 0; }

  IntModel& model(uint32_t j, int32_t r1, int32_t r2, int32_t r3) {
    uint64_t nb = uint64_t(magnitude(r1)) + magnitude(r2) + magnitude(r3);
    uint64_t expected = (uint64_t(mean_[j]) + 2 * (nb * 16 / 3) + previous_scaled_) / 4;
    return m_.magnitude[component_group(j)][magnitude_bucket(expected)];
  }

  BitModel& sign(uint32_t j, int32_t r1, int32_t r2, int32_t r3) {
    int64_t s = int64_t(r1) + r2 - r3;
    return m_.sign[component_group(j)][s > 0 ? 1 : (s < 0 ? 2 : 0)];
  }

  void absorb(uint32_t j, int32_t r) {
    uint64_t m16 = uint64_t(magnitude(r)) * 16;
    uint32_t next = j + 1 < n_ ? mean_[j + 1] : mean_[j];
    previous_scaled_ = m16 * next / mean_[j];
    if (previous_scaled_ > (uint64_t(1) << 40)) previous_scaled_ = uint64_t(1) << 40;
    mean_[j] = update_mean(mean_[j], r);
  }

 private:
  ResidualModels& m_;
  uint32_t* mean_;
  uint32_t n_;
  uint64_t previous_scaled_ = 0;
};

#if defined(__GNUC__)
#define DMC_ALWAYS_INLINE inline __attribute__((always_inline))
#else
#define DMC_ALWAYS_INLINE inline
#endif

// One component of the decoder's version of the loop the encoder writes
// with ResidualContexts: the same context, from the same state.
DMC_ALWAYS_INLINE void decode_component(RangeDecoder& dec, IntModel* mags, BitModel* signs, uint32_t* mean,
                                        uint64_t& scaled, int32_t r1, int32_t r2, int32_t r3, int32_t* out,
                                        uint32_t next_offset) {
  uint64_t nb = uint64_t(magnitude(r1)) + magnitude(r2) + magnitude(r3);
  uint64_t expected = (uint64_t(mean[0]) + 2 * (nb * 16 / 3) + scaled) / 4;
  int64_t s = int64_t(r1) + r2 - r3;
  int32_t r = decode_signed(dec, mags[magnitude_bucket(expected)], signs[s > 0 ? 1 : (s < 0 ? 2 : 0)]);
  *out = r;
  // Most residuals are zero: skip the division (on the serial path from one
  // component's value to the next one's context) when its result is zero.
  if (r == 0) {
    scaled = 0;
  } else {
    scaled = uint64_t(magnitude(r)) * 16 * mean[next_offset] / mean[0];
    if (scaled > (uint64_t(1) << 40)) scaled = uint64_t(1) << 40;
  }
  mean[0] = update_mean(mean[0], r);
}

// All N components of a gate-predicted vertex; the component groups are
// walked as three plain loops.
inline void decode_gate_residuals(RangeDecoder& dec, ResidualModels& m, uint32_t* mean, const int32_t* r1,
                                  const int32_t* r2, const int32_t* r3, int32_t* res, uint32_t n) {
  if (n == 0) return;
  uint64_t scaled = 0;
  const uint32_t last = n - 1, e0 = n < 4 ? n : 4, e1 = n < 16 ? n : 16;
  uint32_t j = 0;
  for (; j < e0; ++j)
    decode_component(dec, m.magnitude[0], m.sign[0], mean + j, scaled, r1[j], r2[j], r3[j], res + j, j < last);
  for (; j < e1; ++j)
    decode_component(dec, m.magnitude[1], m.sign[1], mean + j, scaled, r1[j], r2[j], r3[j], res + j, j < last);
  for (; j < n; ++j)
    decode_component(dec, m.magnitude[2], m.sign[2], mean + j, scaled, r1[j], r2[j], r3[j], res + j, j < last);
}

}  // namespace dmc
