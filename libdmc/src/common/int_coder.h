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
  int n = 0;
  while (v) {
    ++n;
    v >>= 1;
  }
  return n;
}

// |value| must be below 2^(kMaxExpBits + 1). Coder is RangeEncoder or
// BitCost (same decisions, model updates and cost, no bytes).
template <typename Coder>
inline void encode_int(Coder& enc, IntModel& m, int32_t value) {
  enc.encode(m.nonzero, value != 0);
  if (value == 0) return;
  enc.encode(m.sign, value < 0);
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

// Never fails: any bit pattern decodes to some value below 2^(kMaxExpBits+1).
inline int32_t decode_int(RangeDecoder& dec, IntModel& m) {
  if (!dec.decode(m.nonzero)) return 0;
  int negative = dec.decode(m.sign);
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

}  // namespace dmc
