// The entropy coder of bitstream 2.x (spec/bitstream.md, section 4): range
// ANS with a 32-bit state, 16-bit renormalisation and 15-bit probabilities,
// over adaptive 16-symbol models and adaptive binary models.
//
// Why rANS over 1.0's binary range coder: a residual is one multi-symbol
// decode (its magnitude class) instead of up to 28 binary decisions, raw
// mantissa bits cost one shift, and decoding takes no data-dependent branch
// but the rare renormalisation. Integer-only, so every platform agrees bit
// for bit.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "range_coder.h"  // BitModel: 2.x keeps 1.0's two-rate binary models

namespace dmc {

constexpr int kRansProbBits = 15;
constexpr uint32_t kRansTotal = 1u << kRansProbBits;
constexpr uint32_t kRansLow = 1u << 16;  // state lives in [2^16, 2^32)
constexpr int kSymbols = 16;
// Cumulative counts run over kRansTotal - kSymbols; symbol s codes with
// frequency (its count + 1), so no symbol ever has probability zero.
constexpr uint32_t kCdfTotal = kRansTotal - kSymbols;

// An adaptive distribution over 16 symbols. cum[i] is the count below
// symbol i (cum[0] = 0, cum[16] = kCdfTotal); each coded symbol moves the
// distribution toward itself by 2^-rate, the rate slowing from 1/8 to 1/128
// as the model sees more symbols (fast learning first, precision later).
// Each symbol also has a binary model for the first bit below its leading
// one (magnitudes within a class are not uniform: smaller ones are likelier).
// find() and update() are 16-lane integer operations: vector code where the
// target has 128-bit vectors, the scalar loop elsewhere, the same result.
struct SymbolModel {
  uint16_t cum[kSymbols + 1];
  uint16_t seen;
  BitModel nonzero;
  BitModel top[kSymbols];

  SymbolModel() {
    for (int i = 0; i <= kSymbols; ++i) cum[i] = uint16_t(uint32_t(i) * kCdfTotal / kSymbols);
    seen = 0;
  }
  // Starts peaked at symbol |centre|, halving per symbol of distance: a
  // context knows roughly which magnitude class it expects, and a uniform
  // start would pay for unused symbols until the model had learnt them away.
  explicit SymbolModel(int centre) {
    uint64_t w[kSymbols], total = 0;
    for (int t = 0; t < kSymbols; ++t) {
      const int d = t > centre ? t - centre : centre - t;
      w[t] = uint64_t(1) << (16 - d);
      total += w[t];
    }
    uint64_t below = 0;
    for (int i = 0; i < kSymbols; ++i) {
      cum[i] = uint16_t(below * kCdfTotal / total);
      below += w[i];
    }
    cum[kSymbols] = uint16_t(kCdfTotal);
    seen = 0;
  }
  uint32_t start(int s) const { return uint32_t(cum[s]) + uint32_t(s); }
  uint32_t freq(int s) const { return uint32_t(cum[s + 1]) - cum[s] + 1; }
  int rate() const { return 3 + (seen >= 8) + (seen >= 24) + (seen >= 64) + (seen >= 160); }
  // The symbol whose interval holds |slot| (slot < kRansTotal): how many of
  // the starts 1..15 are at most slot.
  int find(uint32_t slot) const;
  void update(int s);

  int find_scalar(uint32_t slot) const {
    int s = 0;
    for (int i = 1; i < kSymbols; ++i) s += int(uint32_t(cum[i]) + uint32_t(i) <= slot);
    return s;
  }
  void update_scalar(int s) {
    const int r = rate();
    for (int i = 1; i < kSymbols; ++i) {
      uint32_t c = cum[i];
      cum[i] = uint16_t(i > s ? c + ((kCdfTotal - c) >> r) : c - (c >> r));
    }
    if (seen < 255) ++seen;
  }
};

}  // namespace dmc

#if defined(__SSE2__)
#include <emmintrin.h>
namespace dmc {
// Starts are below 2^15, so signed 16-bit compares order them correctly.
inline int SymbolModel::find(uint32_t slot) const {
  const __m128i iota_lo = _mm_setr_epi16(0, 1, 2, 3, 4, 5, 6, 7), iota_hi = _mm_setr_epi16(8, 9, 10, 11, 12, 13, 14, 15);
  const __m128i lo = _mm_add_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(cum)), iota_lo);
  const __m128i hi = _mm_add_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(cum + 8)), iota_hi);
  const __m128i x = _mm_set1_epi16(int16_t(slot));
  // Lanes with start > slot: starts ascend, so they are the top lanes, and
  // the lowest set mask bit tells how many (lane 0, start 0, never is).
  const unsigned m = unsigned(_mm_movemask_epi8(_mm_cmpgt_epi16(lo, x))) |
                     unsigned(_mm_movemask_epi8(_mm_cmpgt_epi16(hi, x))) << 16;
  return m ? (__builtin_ctz(m) >> 1) - 1 : 15;
}
inline void SymbolModel::update(int s) {
  const __m128i iota_lo = _mm_setr_epi16(0, 1, 2, 3, 4, 5, 6, 7), iota_hi = _mm_setr_epi16(8, 9, 10, 11, 12, 13, 14, 15);
  const __m128i sv = _mm_set1_epi16(int16_t(s)), total = _mm_set1_epi16(int16_t(kCdfTotal));
  const __m128i r = _mm_cvtsi32_si128(rate());
  __m128i* p = reinterpret_cast<__m128i*>(cum);
  for (int half = 0; half < 2; ++half) {
    const __m128i c = _mm_loadu_si128(p + half);
    const __m128i up = _mm_cmpgt_epi16(half ? iota_hi : iota_lo, sv);  // lanes above s grow
    const __m128i grow = _mm_srl_epi16(_mm_sub_epi16(total, c), r);
    const __m128i shrink = _mm_srl_epi16(c, r);
    const __m128i next = _mm_add_epi16(_mm_sub_epi16(c, _mm_andnot_si128(up, shrink)), _mm_and_si128(up, grow));
    _mm_storeu_si128(p + half, next);
  }
  if (seen < 255) ++seen;
}
}  // namespace dmc
#elif defined(__wasm_simd128__)
#include <wasm_simd128.h>
namespace dmc {
inline int SymbolModel::find(uint32_t slot) const {
  const v128_t iota_lo = wasm_i16x8_make(0, 1, 2, 3, 4, 5, 6, 7), iota_hi = wasm_i16x8_make(8, 9, 10, 11, 12, 13, 14, 15);
  const v128_t lo = wasm_i16x8_add(wasm_v128_load(cum), iota_lo);
  const v128_t hi = wasm_i16x8_add(wasm_v128_load(cum + 8), iota_hi);
  const v128_t x = wasm_i16x8_splat(int16_t(slot));
  const unsigned m = unsigned(wasm_i16x8_bitmask(wasm_i16x8_gt(lo, x))) |
                     unsigned(wasm_i16x8_bitmask(wasm_i16x8_gt(hi, x))) << 8;
  return m ? __builtin_ctz(m) - 1 : 15;
}
inline void SymbolModel::update(int s) {
  const v128_t iota_lo = wasm_i16x8_make(0, 1, 2, 3, 4, 5, 6, 7), iota_hi = wasm_i16x8_make(8, 9, 10, 11, 12, 13, 14, 15);
  const v128_t sv = wasm_i16x8_splat(int16_t(s)), total = wasm_i16x8_splat(int16_t(kCdfTotal));
  const uint32_t r = uint32_t(rate());
  for (int half = 0; half < 2; ++half) {
    const v128_t c = wasm_v128_load(cum + 8 * half);
    const v128_t up = wasm_i16x8_gt(half ? iota_hi : iota_lo, sv);
    const v128_t grow = wasm_u16x8_shr(wasm_i16x8_sub(total, c), r);
    const v128_t shrink = wasm_u16x8_shr(c, r);
    const v128_t next = wasm_i16x8_add(wasm_i16x8_sub(c, wasm_v128_andnot(shrink, up)), wasm_v128_and(up, grow));
    wasm_v128_store(cum + 8 * half, next);
  }
  if (seen < 255) ++seen;
}
}  // namespace dmc
#else
namespace dmc {
inline int SymbolModel::find(uint32_t slot) const { return find_scalar(slot); }
inline void SymbolModel::update(int s) { update_scalar(s); }
}  // namespace dmc
#endif

namespace dmc {

// Records what is coded in decoding order, then writes the state backwards
// (rANS encodes last symbol first). The output is the final state as 4
// little-endian bytes, then the 16-bit words in the order the decoder reads
// them.
class RansEncoder {
 public:
  void put_symbol(SymbolModel& m, int s) {
    ops_.push_back({uint16_t(m.start(s)), uint16_t(m.freq(s)), uint8_t(kRansProbBits)});
    m.update(s);
  }
  void put_bit(BitModel& m, int bit) {
    const uint32_t p0 = m.p0();
    ops_.push_back({uint16_t(bit ? p0 : 0), uint16_t(bit ? kRansTotal - p0 : p0), uint8_t(kRansProbBits)});
    m.update(bit);
  }
  // |bits| <= 16 equiprobable bits.
  void put_raw(uint32_t value, int bits) {
    if (bits > 0) ops_.push_back({uint16_t(value), 1, uint8_t(bits)});
  }
  void finish(std::vector<uint8_t>* out) const {
    std::vector<uint16_t> words;
    uint64_t x = kRansLow;
    for (size_t i = ops_.size(); i-- > 0;) {
      const Op& o = ops_[i];
      const uint64_t limit = (uint64_t(1) << (32 - o.bits)) * o.freq;
      if (x >= limit) {
        words.push_back(uint16_t(x));
        x >>= 16;
      }
      x = ((x / o.freq) << o.bits) + x % o.freq + o.start;
    }
    for (int b = 0; b < 4; ++b) out->push_back(uint8_t(x >> (8 * b)));
    for (size_t i = words.size(); i-- > 0;) {
      out->push_back(uint8_t(words[i]));
      out->push_back(uint8_t(words[i] >> 8));
    }
  }

 private:
  struct Op {
    uint16_t start;
    uint16_t freq;  // 1..32768 fits: a binary model's frequency is below 32768
    uint8_t bits;
  };
  std::vector<Op> ops_;
};

#if defined(__GNUC__)
#define DMC_RANS_INLINE inline __attribute__((always_inline))
#else
#define DMC_RANS_INLINE inline
#endif

// Reads what RansEncoder wrote. Past the end it reads zero words and
// records the overrun; an honest body is read exactly and ends in the
// encoder's initial state, which exhausted_exactly() checks.
class RansDecoder {
 public:
  RansDecoder() = default;
  RansDecoder(const uint8_t* data, size_t size) { init(data, size); }
  void init(const uint8_t* data, size_t size) {
    p_ = data;
    end_ = data + size;
    if (size < 4 || (size & 1)) {
      bad_ = true;
      x_ = kRansLow;
      p_ = end_;
      return;
    }
    x_ = uint32_t(p_[0]) | uint32_t(p_[1]) << 8 | uint32_t(p_[2]) << 16 | uint32_t(p_[3]) << 24;
    p_ += 4;
    if (x_ < kRansLow) {
      bad_ = true;
      x_ = kRansLow;
    }
  }

  DMC_RANS_INLINE int symbol(SymbolModel& m) {
    const uint32_t slot = x_ & (kRansTotal - 1);
    const int s = m.find(slot);
    x_ = m.freq(s) * (x_ >> kRansProbBits) + slot - m.start(s);
    renormalise();
    m.update(s);
    return s;
  }
  DMC_RANS_INLINE int bit(BitModel& m) {
    const uint32_t slot = x_ & (kRansTotal - 1), p0 = m.p0();
    const int b = slot >= p0;
    x_ = (b ? kRansTotal - p0 : p0) * (x_ >> kRansProbBits) + slot - (b ? p0 : 0);
    renormalise();
    m.update(b);
    return b;
  }
  // |bits| <= 16.
  DMC_RANS_INLINE uint32_t raw(int bits) {
    const uint32_t v = x_ & ((1u << bits) - 1);
    x_ >>= bits;
    renormalise();
    return v;
  }
  bool exhausted_exactly() const { return !bad_ && p_ == end_ && x_ == kRansLow; }

 private:
  DMC_RANS_INLINE void renormalise() {
    if (x_ < kRansLow) {
      uint32_t w = 0;
      if (end_ - p_ >= 2) {
        w = uint32_t(p_[0]) | uint32_t(p_[1]) << 8;
        p_ += 2;
      } else {
        bad_ = true;
      }
      x_ = (x_ << 16) | w;
    }
  }

  const uint8_t* p_ = nullptr;
  const uint8_t* end_ = nullptr;
  uint32_t x_ = kRansLow;
  bool bad_ = false;
};

}  // namespace dmc
