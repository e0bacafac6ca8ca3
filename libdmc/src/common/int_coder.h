// Signed integers on the binary range coder: a zero flag, a sign, then the
// magnitude in Exp-Golomb form (unary exponent, adaptive; first mantissa bit
// adaptive, the rest equiprobable). One IntModel is one adaptive context.
#pragma once

#include <cstdint>

#include "format.h"
#include "range_coder.h"

namespace dmc {

struct IntModel {
  BitModel nonzero;
  BitModel sign;
  BitModel prefix[kMaxExpBits];
  BitModel top[kMaxExpBits + 1];
};

inline int bit_length(uint32_t v) {
#if defined(__GNUC__)
  return v ? 32 - __builtin_clz(v) : 0;
#else
  int n = 0;
  while (v) {
    ++n;
    v >>= 1;
  }
  return n;
#endif
}

// |value| must be below 2^(kMaxExpBits + 1). Coder is RangeEncoder or
// BitCost (same decisions, model updates and cost, no bytes). The sign may
// come from a model of its own context.
template <typename Coder>
inline void encode_signed(Coder& enc, IntModel& m, BitModel& sign, int32_t value) {
  enc.encode(m.nonzero, value != 0);
  if (value == 0) return;
  enc.encode(sign, value < 0);
  uint32_t mag = value < 0 ? uint32_t(-int64_t(value)) : uint32_t(value);
  // Exp-Golomb of mag - 1: exponent e = bit_length(mag) - 1.
  int e = bit_length(mag) - 1;
  for (int i = 0; i < e; ++i) enc.encode(m.prefix[i], 1);
  if (e < kMaxExpBits) enc.encode(m.prefix[e], 0);
  if (e > 0) {
    uint32_t rest = mag - (1u << e);
    enc.encode(m.top[e], int((rest >> (e - 1)) & 1));
    if (e > 1) enc.encode_direct(rest & ((1u << (e - 1)) - 1), e - 1);
  }
}

template <typename Coder>
inline void encode_int(Coder& enc, IntModel& m, int32_t value) {
  encode_signed(enc, m, m.sign, value);
}

// Never fails: any bit pattern decodes to some value below 2^(kMaxExpBits+1).
#if defined(__GNUC__)
__attribute__((always_inline))
#endif
inline int32_t decode_signed(RangeDecoder& dec, IntModel& m, BitModel& sign) {
  if (!dec.decode(m.nonzero)) return 0;
  int negative = dec.decode(sign);
  int e = 0;
  while (e < kMaxExpBits && dec.decode(m.prefix[e])) ++e;
  uint32_t mag = 1u << e;
  if (e > 0) {
    uint32_t rest = uint32_t(dec.decode(m.top[e])) << (e - 1);
    if (e > 1) rest |= dec.decode_direct(e - 1);
    mag += rest;
  }
  return negative ? -int32_t(mag) : int32_t(mag);
}

inline int32_t decode_int(RangeDecoder& dec, IntModel& m) { return decode_signed(dec, m, m.sign); }

// Ideal cost in bits of coding |value| with the models in their current
// state, without updating them (the encoder's rate-distortion choices).
template <typename CostFn>
inline double signed_cost(const IntModel& m, const BitModel& sign, int32_t value, CostFn cost) {
  auto bit = [&](const BitModel& b, int x) {
    uint32_t p = b.p0();
    return cost(x ? (1u << 15) - p : p);
  };
  double bits = bit(m.nonzero, value != 0);
  if (value == 0) return bits;
  bits += bit(sign, value < 0);
  uint32_t mag = value < 0 ? uint32_t(-int64_t(value)) : uint32_t(value);
  int e = 0;
  for (uint32_t t = mag; t > 1; t >>= 1) ++e;
  for (int i = 0; i < e; ++i) bits += bit(m.prefix[i], 1);
  if (e < kMaxExpBits) bits += bit(m.prefix[e], 0);
  if (e > 0) {
    bits += bit(m.top[e], int(((mag - (1u << e)) >> (e - 1)) & 1));
    bits += e - 1;
  }
  return bits;
}

inline uint32_t magnitude(int32_t v) { return v < 0 ? uint32_t(-int64_t(v)) : uint32_t(v); }

// Scale-free contexts: an expected magnitude (in 1/16 units) maps to one of
// kMagnitudeBuckets half-octave buckets, so one set of adaptive models
// serves signals of every scale and learns from all of them at once.
constexpr int kMagnitudeBuckets = 24;
constexpr int magnitude_bucket_reference(uint64_t expected16) {
  int b = 0;
  while (expected16 >= 2 && b < kMagnitudeBuckets - 2) {
    expected16 = (expected16 * 181) >> 8;
    ++b;
  }
  return b;
}

// The same by table: the bucket reaches its cap below kBucketTableSize.
constexpr uint32_t kBucketTableSize = 8192;
struct BucketTable {
  uint8_t b[kBucketTableSize];
  constexpr BucketTable() : b() {
    for (uint32_t x = 0; x < kBucketTableSize; ++x) b[x] = uint8_t(magnitude_bucket_reference(x));
  }
};
constexpr BucketTable kBucketTable;
static_assert(magnitude_bucket_reference(kBucketTableSize - 1) == kMagnitudeBuckets - 2,
              "the bucket table must reach the cap");
inline int magnitude_bucket(uint64_t expected16) {
  return expected16 < kBucketTableSize ? kBucketTable.b[expected16] : kMagnitudeBuckets - 2;
}

// Running mean of |x| in 1/16 units: m += (16 |x| - m) / 16, floored, >= 1.
inline uint32_t update_mean(uint32_t mean, int32_t x) {
  int64_t d = int64_t(magnitude(x)) * 16 - int64_t(mean);
  int64_t m = int64_t(mean) + (d >> 4);  // floor(d / 16): arithmetic shift
  return m < 1 ? 1u : uint32_t(m);
}

}  // namespace dmc
