#include "crc32.h"

namespace dmc {

namespace {
struct Table {
  uint32_t t[256];
  constexpr Table() : t() {
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
  }
};
constexpr Table kTable;
}  // namespace

uint32_t crc32_update(uint32_t crc, const uint8_t* data, size_t size) {
  crc = ~crc;
  for (size_t i = 0; i < size; ++i) crc = kTable.t[(crc ^ data[i]) & 0xFF] ^ (crc >> 8);
  return ~crc;
}

uint32_t stream_crc(const uint8_t* data, size_t size, size_t field) {
  static const uint8_t zero[4] = {0, 0, 0, 0};
  uint32_t c = crc32_update(0, data, field);
  c = crc32_update(c, zero, 4);
  return crc32_update(c, data + field + 4, size - field - 4);
}

}  // namespace dmc
