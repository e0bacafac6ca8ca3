// What a stream of |size| bytes can make the decoder spend, whatever its
// header claims (spec/bitstream.md sections 3 and 12): shared by the limits
// test and fuzz_decode, which checks it on every input.
#pragma once

#include <cmath>
#include <cstdint>

#include "dmc/dmc_decode.h"

namespace dmc {
namespace bounds {

// Decisions per byte the section-size rules allow (spec section 3).
constexpr uint64_t kDecisionsPerByte = 4096;

// The decoder's working memory: per claimed triangle a fixed amount (the
// caller must hand over the 3M indices, hash-checked, before any of it is
// allocated), and otherwise what the section sizes allow: 50 bytes per
// feature value (V x N <= 4096 (residual bytes + 8); 12 bytes per value and
// 38 per vertex: traversal state, the recorded traversal order and its
// events), 12 per average value, 4 per basis value, plus the fixed models
// and arena padding. So about 200 KB per stream byte at most, whatever the
// header claims: the format lets a byte carry up to 4096 values.
constexpr uint64_t kScratchPerTriangle = 128;
constexpr uint64_t kScratchPerStreamByte = 50 * kDecisionsPerByte;
constexpr uint64_t kScratchFixed = 32 * 1024;

inline uint64_t max_scratch(uint64_t stream_bytes, uint64_t triangles) {
  return kScratchFixed + kScratchPerTriangle * triangles + kScratchPerStreamByte * (stream_bytes + 24);
}

// Bitstream 2.x (spec section 3): a rANS body carries at most 16384 symbols
// per byte. Every average and basis value is at least one symbol, and so is
// every vertex of the residual section, but not every feature value: a gate
// vertex that codes no component group is one symbol whatever N is. So
// V <= 16384 (residual bytes + 8) bounds the vertices, and V x N is bounded
// only through the work cap: N <= 3T gives V N^2 <= 3 V T N <= W x size (W
// the work cap per byte), hence (V N)^2 <= 16384 (residual bytes + 8) W size.
// With the default W = 2^22 that is V N <= 2^18 (size + 8): 64 times 1.x's
// 4096 values per byte.
constexpr uint64_t kSymbolsPerByte2 = 16384;
// Per vertex (V <= 16384 per residual byte): 42 bytes (offsets 4, traversal
// 5, event 24, order 4, offers 1, group count 4), rounded up to cover the
// 12 bytes per average value and 4 per basis value of the other sections,
// the N models and the arena padding.
constexpr uint64_t kScratchPerSymbol2 = 48;
constexpr uint64_t kScratchPerFeature2 = 12;  // features, residuals, packed floats

// The largest V x N a 2.x header may claim with |residual_bytes| of
// residuals in a |size|-byte stream under work cap |work_per_byte|:
// floor(sqrt(16384 (residual_bytes + 8) x work_per_byte x size)).
inline uint64_t max_features2(uint64_t size, uint64_t residual_bytes, uint64_t work_per_byte) {
  const long double p = (long double)(kSymbolsPerByte2 * (residual_bytes + 8)) * (long double)work_per_byte *
                        (long double)size;
  uint64_t r = uint64_t(std::sqrt(p));
  while (r > 0 && (long double)r * (long double)r > p) --r;
  while ((long double)(r + 1) * (long double)(r + 1) <= p) ++r;
  return r;
}

inline uint64_t max_scratch2(uint64_t stream_bytes, uint64_t triangles, uint64_t work_per_byte) {
  return kScratchFixed + kScratchPerTriangle * triangles +
         kScratchPerFeature2 * max_features2(stream_bytes, stream_bytes, work_per_byte) +
         kScratchPerSymbol2 * kSymbolsPerByte2 * (stream_bytes + 24);
}

// Checks |info| (from dmc_read_info on |size| bytes with |lim|) against the
// rules; returns nullptr or the name of the broken bound.
inline const char* check(const dmc_info& info, uint64_t size, const dmc_limits& lim) {
  const uint64_t V = info.vertex_count, M = info.triangle_count, T = info.target_count,
                 N = info.basis_size;
  const uint64_t* s = info.section_bytes;
  if (V > lim.max_vertices || M > lim.max_triangles || T > lim.max_targets || N > lim.max_basis_size)
    return "count above its limit";
  if (info.output_bytes != 12 * V * T || info.output_floats != 3 * V * T) return "output size";
  if (info.output_bytes > lim.max_output_bytes) return "output above its limit";
  if (3 * V * T * N > lim.max_work_per_byte * size) return "work above its limit";
  uint64_t total = 0;
  for (int i = 0; i < DMC_SECTION_COUNT; ++i) total += s[i];
  if (total != size) return "sections do not add up to the stream";
  if (info.bitstream_major >= 2) {
    const uint64_t S = kSymbolsPerByte2;
    const uint64_t s0 = s[DMC_SECTION_AVERAGE], s1 = s[DMC_SECTION_BASIS], s2 = s[DMC_SECTION_FLAGS],
                   s3 = s[DMC_SECTION_RESIDUALS];
    if (s0 < 9 || (s0 - 5) % 2) return "average body not a rANS body";
    if (3 * T > S * (s0 - 5 + 8)) return "targets without average bytes";
    if (N > 65535) return "basis size above 65535";
    if (N > 0) {
      if (s1 < 5 * N + 4 || (s1 - 5 * N) % 2) return "basis body not a rANS body";
      if (3 * T * N > S * (s1 - 5 * N + 8)) return "basis without bytes";
      if (s3 < 4 || s3 % 2) return "residual body not a rANS body";
      if (V > S * (s3 + 8)) return "vertices without residual bytes";
      if (V * N > max_features2(size, s3, lim.max_work_per_byte)) return "features beyond the work cap";
      if (info.strategy == 0 ? s2 != 0 : (s2 < 4 || s2 % 2)) return "flag section against the strategy";
    } else if (s1 || s2 || s3) {
      return "sections without a basis";
    }
    if (info.scratch_bytes > max_scratch2(size, N ? M : 0, lim.max_work_per_byte)) return "scratch above its bound";
    return nullptr;
  }
  // Every count the decoder loops over is carried by bytes.
  if (3 * T > kDecisionsPerByte * (s[DMC_SECTION_AVERAGE] + 8)) return "targets without average bytes";
  if (N > 0 && 3 * T * N > kDecisionsPerByte * (s[DMC_SECTION_BASIS] + 8)) return "basis without bytes";
  if (N > 0 && V * N > kDecisionsPerByte * (s[DMC_SECTION_RESIDUALS] + 8)) return "features without bytes";
  if (N * 5 > s[DMC_SECTION_BASIS]) return "basis steps without bytes";
  if (info.scratch_bytes > max_scratch(size, N ? M : 0)) return "scratch above its bound";
  return nullptr;
}

}  // namespace bounds
}  // namespace dmc
