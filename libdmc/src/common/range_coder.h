// Adaptive binary range coder (LZMA-style carry-less low/range arithmetic)
// with two-rate probability models. Integer-only, so encoder and decoder
// agree bit for bit on every platform.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace dmc {

constexpr int kProbBits = 15;
constexpr uint32_t kProbOne = 1u << kProbBits;
constexpr uint32_t kTopValue = 1u << 24;

// Probability of a zero bit, kept as the mean of a fast and a slow estimate:
// the fast one follows local changes, the slow one is precise once settled.
struct BitModel {
  uint16_t fast = kProbOne / 2;
  uint16_t slow = kProbOne / 2;

  uint32_t p0() const { return (uint32_t(fast) + uint32_t(slow)) >> 1; }
  void update(int bit) {
    if (bit) {
      fast = uint16_t(fast - (fast >> 4));
      slow = uint16_t(slow - (slow >> 7));
    } else {
      fast = uint16_t(fast + ((kProbOne - fast) >> 4));
      slow = uint16_t(slow + ((kProbOne - slow) >> 7));
    }
  }
};

class RangeEncoder {
 public:
  explicit RangeEncoder(std::vector<uint8_t>* out) : out_(out) {}

  void encode(BitModel& m, int bit) {
    uint32_t bound = (range_ >> kProbBits) * m.p0();
    if (!bit) {
      range_ = bound;
    } else {
      low_ += bound;
      range_ -= bound;
    }
    m.update(bit);
    while (range_ < kTopValue) {
      range_ <<= 8;
      shift_low();
    }
  }

  // Equiprobable bits, for the low-order bits of large magnitudes.
  void encode_direct(uint32_t value, int bits) {
    for (int i = bits - 1; i >= 0; --i) {
      range_ >>= 1;
      if ((value >> i) & 1) low_ += range_;
      while (range_ < kTopValue) {
        range_ <<= 8;
        shift_low();
      }
    }
  }

  void finish() {
    for (int i = 0; i < 5; ++i) shift_low();
  }

 private:
  void shift_low() {
    if (uint32_t(low_) < 0xFF000000u || (low_ >> 32) != 0) {
      uint8_t carry = uint8_t(low_ >> 32);
      uint8_t temp = cache_;
      do {
        out_->push_back(uint8_t(temp + carry));
        temp = 0xFF;
      } while (--cache_size_ != 0);
      cache_ = uint8_t(low_ >> 24);
    }
    ++cache_size_;
    low_ = (low_ & 0x00FFFFFFu) << 8;
  }

  std::vector<uint8_t>* out_;
  uint64_t low_ = 0;
  uint32_t range_ = 0xFFFFFFFFu;
  uint8_t cache_ = 0;
  uint64_t cache_size_ = 1;
};

// Reads what RangeEncoder wrote. Past the end of its bytes it reads zeros and
// records the overrun; an honest stream is consumed exactly, so callers check
// exhausted_exactly() once per section instead of on every bit.
class RangeDecoder {
 public:
  RangeDecoder() = default;
  RangeDecoder(const uint8_t* data, size_t size) { init(data, size); }

  void init(const uint8_t* data, size_t size) {
    cur_ = data;
    end_ = data + size;
    overrun_ = false;
    range_ = 0xFFFFFFFFu;
    code_ = 0;
    first_ = next_byte();
    for (int i = 0; i < 4; ++i) code_ = (code_ << 8) | next_byte();
  }

  int decode(BitModel& m) {
    uint32_t bound = (range_ >> kProbBits) * m.p0();
    uint32_t bit = code_ >= bound ? 1u : 0u;
    // Selects rather than branches: these decisions are the least
    // predictable branches of the decoder.
    code_ -= bound & (0u - bit);
    range_ = bit ? range_ - bound : bound;
    uint16_t f0 = uint16_t(m.fast + ((kProbOne - m.fast) >> 4)), f1 = uint16_t(m.fast - (m.fast >> 4));
    uint16_t s0 = uint16_t(m.slow + ((kProbOne - m.slow) >> 7)), s1 = uint16_t(m.slow - (m.slow >> 7));
    m.fast = bit ? f1 : f0;
    m.slow = bit ? s1 : s0;
    while (range_ < kTopValue) {
      range_ <<= 8;
      code_ = (code_ << 8) | next_byte();
    }
    return int(bit);
  }

  uint32_t decode_direct(int bits) {
    uint32_t value = 0;
    for (int i = 0; i < bits; ++i) {
      range_ >>= 1;
      uint32_t bit = code_ >= range_ ? 1u : 0u;
      code_ -= range_ & (0u - bit);
      value = (value << 1) | bit;
      while (range_ < kTopValue) {
        range_ <<= 8;
        code_ = (code_ << 8) | next_byte();
      }
    }
    return value;
  }

  // True when every byte was consumed, none beyond, and the leading byte
  // (always zero from the encoder) was zero.
  bool exhausted_exactly() const { return !overrun_ && cur_ == end_ && first_ == 0; }
  bool overrun() const { return overrun_; }

 private:
  uint8_t next_byte() {
    if (cur_ == end_) {
      overrun_ = true;
      return 0;
    }
    return *cur_++;
  }

  const uint8_t* cur_ = nullptr;
  const uint8_t* end_ = nullptr;
  bool overrun_ = false;
  uint8_t first_ = 0;
  uint32_t range_ = 0xFFFFFFFFu;
  uint32_t code_ = 0;
};

}  // namespace dmc

namespace dmc {

// Counts the ideal code length, in bits, of the decisions an encoder would
// make, updating models exactly as RangeEncoder does. Used by the encoder to
// compare choices without writing them.
class BitCost {
 public:
  void encode(BitModel& m, int bit) {
    uint32_t p = m.p0();
    bits_ += cost_of(bit ? kProbOne - p : p);
    m.update(bit);
  }
  void encode_direct(uint32_t, int bits) { bits_ += bits; }
  double bits() const { return bits_; }

  // -log2(p / kProbOne), tabulated at 12-bit resolution.
  static double cost_of(uint32_t p);

 private:
  double bits_ = 0;
};

}  // namespace dmc
