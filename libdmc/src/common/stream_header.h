// The stream header and section table (spec/bitstream.md, "Header"), parsed
// and written by one piece of code so that encoder and decoder cannot drift.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "dmc/dmc_decode.h"

namespace dmc {

enum SectionId { kAverage = 0, kBasis = 1, kFlags = 2, kResiduals = 3, kSectionCount = 4 };

struct StreamHeader {
  uint8_t major = 0, minor = 0, flags = 0;
  uint8_t strategy = 0, cost = 0, predictor = 0;
  int16_t quant_bits_q8 = 0;
  uint32_t connectivity_hash = 0;
  uint32_t base_hash = 0;
  uint32_t crc = 0;
  uint32_t vertex_count = 0, triangle_count = 0, target_count = 0, basis_size = 0;
  uint32_t section_size[kSectionCount] = {0, 0, 0, 0};
  size_t header_bytes = 0;  // bytes up to the first section
};

struct ParseResult {
  dmc_result code;
  const char* detail;
};

// Parses and validates everything that can be checked without decoding the
// sections, including every count against the bytes that must carry it.
ParseResult parse_header(const uint8_t* data, size_t size, const dmc_limits& limits,
                         StreamHeader* h);

// Writes the header with a zero CRC; seal_stream fills it in once the
// sections follow.
void write_header(const StreamHeader& h, std::vector<uint8_t>& out);
void seal_stream(std::vector<uint8_t>& stream);

// Working memory dmc_decode needs for this header (see decoder.cpp).
uint64_t decoder_scratch_bytes(const StreamHeader& h);

}  // namespace dmc
