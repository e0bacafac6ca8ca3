// Integers on the rANS coder of bitstream 2.x (spec/bitstream.md, section
// 4.3): one adaptive 16-symbol token carries the magnitude class, so a zero
// costs one decode and a nonzero residual at most four (token, sign, the
// adaptive first mantissa bit, the raw rest).
#pragma once

#include <cstdint>

#include "int_coder.h"
#include "rans_coder.h"

namespace dmc {

// A signed value: a binary zero flag (most residuals are zero, and a bit
// decodes in a third of a symbol's time), then for a nonzero value its
// token: e for magnitudes in [2^e, 2^(e+1)) with e < 15, 15 for larger ones
// (then e - 15 in 4 raw bits). Magnitudes stay below 2^27 as in 1.0.
constexpr int kEscapeToken = 15;
constexpr int kEscapeExponent = 15;
constexpr int kMaxExponent = 26;

// Mantissas of up to 26 bits as at most two raw reads of 16.
inline void put_wide_raw(RansEncoder& enc, uint32_t value, int bits) {
  if (bits > 16) {
    enc.put_raw(value >> 16, bits - 16);
    enc.put_raw(value & 0xFFFF, 16);
  } else {
    enc.put_raw(value, bits);
  }
}
DMC_RANS_INLINE uint32_t get_wide_raw(RansDecoder& dec, int bits) {
  if (bits > 16) {
    uint32_t hi = dec.raw(bits - 16);
    return hi << 16 | dec.raw(16);
  }
  return dec.raw(bits);
}

// |value| < 2^27.
inline void put_token_int(RansEncoder& enc, SymbolModel& m, BitModel& sign, int32_t value) {
  const uint32_t mag = magnitude(value);
  enc.put_bit(m.nonzero, mag != 0);
  if (mag == 0) return;
  const int e = bit_length(mag) - 1;
  enc.put_symbol(m, e < kEscapeExponent ? e : kEscapeToken);
  if (e >= kEscapeExponent) enc.put_raw(uint32_t(e - kEscapeExponent), 4);
  enc.put_bit(sign, value < 0);
  if (e == 0) return;
  const uint32_t rest = mag - (1u << e);
  enc.put_bit(m.top[e < kEscapeToken ? e : kEscapeToken], int((rest >> (e - 1)) & 1));
  put_wide_raw(enc, rest & ((1u << (e - 1)) - 1), e - 1);
}

// Sets |bad| for an escaped exponent above kMaxExponent (the value is then
// clamped so the caller's arithmetic stays defined).
DMC_RANS_INLINE int32_t get_token_int(RansDecoder& dec, SymbolModel& m, BitModel& sign, bool& bad) {
  if (!dec.bit(m.nonzero)) return 0;
  const int t = dec.symbol(m);
  int e = t;
  if (t == kEscapeToken) {
    e = kEscapeExponent + int(dec.raw(4));
    if (e > kMaxExponent) {
      bad = true;
      e = kMaxExponent;
    }
  }
  const int negative = dec.bit(sign);
  uint32_t mag = 1;
  if (e > 0) {
    const uint32_t top = uint32_t(dec.bit(m.top[e < kEscapeToken ? e : kEscapeToken]));
    mag = (2u + top) << (e - 1) | get_wide_raw(dec, e - 1);
  }
  return negative ? -int32_t(mag) : int32_t(mag);
}

// The token a magnitude bucket (int_coder.h) expects: bucket b stands for
// a mean magnitude near 2^(b/2 - 3), whose exponent is about b/2 - 3.
inline int bucket_centre(int b) { return b < 6 ? 0 : b / 2 - 3; }

// Classes of a non-negative count (the per-vertex component count): 0..3
// exactly, then two classes per octave up to 191, and 15 for 192 and above
// (the excess in 16 raw bits). Also the context of a count from its
// neighbours' counts.
constexpr uint32_t kCountEscape = 192;
inline int count_class(uint32_t x) {
  if (x < 4) return int(x);
  if (x >= kCountEscape) return 15;
  const int e = bit_length(x) - 1;
  return 2 * e + int((x >> (e - 1)) & 1);
}

// |x| <= kCountEscape + 65535.
inline void put_count(RansEncoder& enc, SymbolModel& m, uint32_t x) {
  const int c = count_class(x);
  enc.put_symbol(m, c);
  if (c == 15) {
    enc.put_raw(x - kCountEscape, 16);
  } else if (c >= 4) {
    const int e = c / 2;
    enc.put_raw(x - (uint32_t(2 + (c & 1)) << (e - 1)), e - 1);
  }
}

DMC_RANS_INLINE uint32_t get_count(RansDecoder& dec, SymbolModel& m) {
  const int c = dec.symbol(m);
  if (c < 4) return uint32_t(c);
  if (c == 15) return kCountEscape + dec.raw(16);
  const int e = c / 2;
  return (uint32_t(2 + (c & 1)) << (e - 1)) + dec.raw(e - 1);
}

}  // namespace dmc
