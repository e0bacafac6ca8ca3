#include "crc32.h"

namespace dmc {

namespace {

// Slicing-by-8 tables, built on first use rather than stored: 8 KB of
// incompressible data would more than double what the table adds to a
// compressed WebAssembly decoder, and bytewise CRC cost as much as a
// decode stage on large streams.
struct Tables {
  uint32_t t[8][256];
  Tables() {
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[0][i] = c;
    }
    for (int s = 1; s < 8; ++s)
      for (uint32_t i = 0; i < 256; ++i) t[s][i] = (t[s - 1][i] >> 8) ^ t[0][t[s - 1][i] & 0xFF];
  }
};

const Tables& tables() {
  static const Tables tables;
  return tables;
}

uint32_t le32(const uint8_t* p) {
  return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
}

}  // namespace

uint32_t crc32_update(uint32_t crc, const uint8_t* data, size_t size) {
  const auto& t = tables().t;
  crc = ~crc;
  for (; size >= 8; size -= 8, data += 8) {
    uint32_t lo = crc ^ le32(data), hi = le32(data + 4);
    crc = t[7][lo & 0xFF] ^ t[6][(lo >> 8) & 0xFF] ^ t[5][(lo >> 16) & 0xFF] ^ t[4][lo >> 24] ^
          t[3][hi & 0xFF] ^ t[2][(hi >> 8) & 0xFF] ^ t[1][(hi >> 16) & 0xFF] ^ t[0][hi >> 24];
  }
  for (; size > 0; --size, ++data) crc = t[0][(crc ^ *data) & 0xFF] ^ (crc >> 8);
  return ~crc;
}

uint32_t stream_crc(const uint8_t* data, size_t size, size_t field) {
  static const uint8_t zero[4] = {0, 0, 0, 0};
  uint32_t c = crc32_update(0, data, field);
  c = crc32_update(c, zero, 4);
  return crc32_update(c, data + field + 4, size - field - 4);
}

}  // namespace dmc
