// CRC-32 (IEEE 802.3, as zlib's crc32) guarding each stream against
// corruption that arithmetic decoding alone could not reveal.
#pragma once

#include <cstddef>
#include <cstdint>

namespace dmc {

uint32_t crc32_update(uint32_t crc, const uint8_t* data, size_t size);

// CRC of a stream with its 4-byte CRC field at |field| taken as zero.
uint32_t stream_crc(const uint8_t* data, size_t size, size_t field);

}  // namespace dmc
