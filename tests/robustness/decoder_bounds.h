// What a stream of |size| bytes can make the decoder spend, whatever its
// header claims (spec/bitstream.md sections 3 and 12): shared by the limits
// test and fuzz_decode, which checks it on every input.
#pragma once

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
