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
#include "token_coder.h"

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

// Bitstream 2.x (spec section 10): each gate vertex first codes how many
// leading components it codes (the rest are zero: at the rates that matter
// most high components round to zero, and skipping them is both smaller
// and a saving of decode time). Components j < L use 1.0's contexts, with the
// previous component's rescaling done by bit lengths instead of a division
// (the division sat on the serial path from one residual to the next).
constexpr int kCountContexts = 16;

struct ResidualModels2 {
  SymbolModel magnitude[kComponentGroups][kMagnitudeBuckets];
  BitModel sign[kComponentGroups][3];
  BitModel reference;
  SymbolModel count[kCountContexts];
  BitModel count_sign[kCountContexts];

  ResidualModels2() {
    for (auto& group : magnitude)
      for (int b = 0; b < kMagnitudeBuckets; ++b) group[b] = SymbolModel(bucket_centre(b));
    for (int c = 0; c < kCountContexts; ++c) count[c] = SymbolModel(1);
  }
};

// A vertex's coded components come in groups of 8 (a count to the
// component costs more bits than the few zeros a group adds); the group
// count is coded as its difference from the mean of its gate vertices'
// group counts, in the context of that mean's class.
constexpr uint32_t kCountGroup = 8;
inline uint32_t coded_components(uint32_t groups, uint32_t n) {
  return uint64_t(groups) * kCountGroup < n ? groups * kCountGroup : n;
}
inline uint32_t count_prediction(uint32_t l1, uint32_t l2, uint32_t l3) {
  return uint32_t((uint64_t(l1) + l2 + l3 + 1) / 3);
}

// |r| at component j in component (j + 1)'s scale, by bit lengths.
DMC_ALWAYS_INLINE uint64_t rescaled(uint32_t mag, uint32_t mean_next, uint32_t mean_this) {
  const uint64_t s = (uint64_t(mag) * 16 << bit_length(mean_next)) >> bit_length(mean_this);
  return s > (uint64_t(1) << 40) ? uint64_t(1) << 40 : s;
}

DMC_ALWAYS_INLINE uint64_t expected_magnitude(uint32_t mean, int32_t r1, int32_t r2, int32_t r3, uint64_t scaled) {
  const uint64_t nb = uint64_t(magnitude(r1)) + magnitude(r2) + magnitude(r3);
  return (uint64_t(mean) + 2 * (nb * 16 / 3) + scaled) / 4;
}

DMC_ALWAYS_INLINE int sign_context(int32_t r1, int32_t r2, int32_t r3) {
  const int64_t s = int64_t(r1) + r2 - r3;
  return s > 0 ? 1 : (s < 0 ? 2 : 0);
}

// The L coded components of a gate vertex (res[j] = 0 beyond them). Sets
// |bad| on an impossible token.
template <int Group>
DMC_ALWAYS_INLINE void decode_group2(RansDecoder& dec, ResidualModels2& m, uint32_t* mean, uint64_t& scaled,
                                     const int32_t* r1, const int32_t* r2, const int32_t* r3, int32_t* res,
                                     uint32_t j, uint32_t end, uint32_t last, bool& bad) {
  for (; j < end; ++j) {
    const uint64_t x = expected_magnitude(mean[j], r1[j], r2[j], r3[j], scaled);
    const int32_t r = get_token_int(dec, m.magnitude[Group][magnitude_bucket(x)],
                                    m.sign[Group][sign_context(r1[j], r2[j], r3[j])], bad);
    res[j] = r;
    scaled = r == 0 ? 0 : rescaled(magnitude(r), mean[j < last ? j + 1 : j], mean[j]);
    mean[j] = update_mean(mean[j], r);
  }
}

inline void decode_gate_residuals2(RansDecoder& dec, ResidualModels2& m, uint32_t* mean, const int32_t* r1,
                                   const int32_t* r2, const int32_t* r3, int32_t* res, uint32_t count,
                                   uint32_t n, bool& bad) {
  uint64_t scaled = 0;
  const uint32_t last = count ? count - 1 : 0;
  const uint32_t e0 = count < 4 ? count : 4, e1 = count < 16 ? count : 16;
  decode_group2<0>(dec, m, mean, scaled, r1, r2, r3, res, 0, e0, last, bad);
  decode_group2<1>(dec, m, mean, scaled, r1, r2, r3, res, e0, e1, last, bad);
  decode_group2<2>(dec, m, mean, scaled, r1, r2, r3, res, e1, count, last, bad);
  for (uint32_t j = count; j < n; ++j) res[j] = 0;
}

}  // namespace dmc
