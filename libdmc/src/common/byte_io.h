// Bounded little-endian reads and writes for the fixed parts of the stream.
// The reader never reads past its end: a short read returns zero and sets a
// sticky failure flag, so a section is checked once after its fields are read.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

namespace dmc {

class ByteReader {
 public:
  ByteReader(const uint8_t* data, size_t size) : cur_(data), end_(data + size) {}

  size_t remaining() const { return size_t(end_ - cur_); }
  const uint8_t* cursor() const { return cur_; }
  bool ok() const { return ok_; }

  uint8_t u8() {
    if (remaining() < 1) return fail<uint8_t>();
    return *cur_++;
  }
  uint16_t u16() {
    if (remaining() < 2) return fail<uint16_t>();
    uint16_t v = uint16_t(cur_[0] | (cur_[1] << 8));
    cur_ += 2;
    return v;
  }
  uint32_t u32() {
    if (remaining() < 4) return fail<uint32_t>();
    uint32_t v = uint32_t(cur_[0]) | (uint32_t(cur_[1]) << 8) | (uint32_t(cur_[2]) << 16) |
                 (uint32_t(cur_[3]) << 24);
    cur_ += 4;
    return v;
  }
  float f32() {
    uint32_t bits = u32();
    float f;
    std::memcpy(&f, &bits, 4);
    return f;
  }
  // LEB128, at most 5 bytes, no overlong encodings, value < 2^32.
  uint32_t varint() {
    uint32_t value = 0;
    for (int i = 0; i < 5; ++i) {
      if (remaining() < 1) return fail<uint32_t>();
      uint8_t b = *cur_++;
      if (i == 4 && (b & 0xF0)) return fail<uint32_t>();
      value |= uint32_t(b & 0x7F) << (7 * i);
      if (!(b & 0x80)) {
        if (i > 0 && b == 0) return fail<uint32_t>();
        return value;
      }
    }
    return fail<uint32_t>();
  }
  // Hands out the next |n| bytes as a sub-range, or fails.
  const uint8_t* take(size_t n) {
    if (remaining() < n) return fail<const uint8_t*>();
    const uint8_t* p = cur_;
    cur_ += n;
    return p;
  }

 private:
  template <typename T>
  T fail() {
    ok_ = false;
    cur_ = end_;
    return T{};
  }

  const uint8_t* cur_;
  const uint8_t* end_;
  bool ok_ = true;
};

inline void put_u8(std::vector<uint8_t>& out, uint8_t v) { out.push_back(v); }
inline void put_u16(std::vector<uint8_t>& out, uint16_t v) {
  out.push_back(uint8_t(v));
  out.push_back(uint8_t(v >> 8));
}
inline void put_u32(std::vector<uint8_t>& out, uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(uint8_t(v >> (8 * i)));
}
inline void put_f32(std::vector<uint8_t>& out, float f) {
  uint32_t bits;
  std::memcpy(&bits, &f, 4);
  put_u32(out, bits);
}
inline void put_varint(std::vector<uint8_t>& out, uint32_t v) {
  while (v >= 0x80) {
    out.push_back(uint8_t(v | 0x80));
    v >>= 7;
  }
  out.push_back(uint8_t(v));
}

}  // namespace dmc
