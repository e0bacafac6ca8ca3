/*
 * dmc_wasm.c - a flat C interface over dmc_decode.h for JavaScript.
 *
 * The JS side cannot rely on struct layouts or 64-bit integers (BigInt), so
 * the wrapper passes only 32-bit values and pointers: dmcw_info writes the
 * header fields into a uint32 array, dmcw_decode takes the decoder's inputs
 * as separate arguments, and dmcw_error_detail returns the last detail string.
 */
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "dmc/dmc_decode.h"

static const char* g_detail = NULL;

#define DMCW_EXPORT __attribute__((used, visibility("default")))

/* Fields written by dmcw_info, in this order (all uint32; quant_bits is the
 * float's bit pattern; 64-bit values are split into low and high words). */
enum {
  W_MAJOR, W_MINOR, W_VERTICES, W_TRIANGLES, W_TARGETS, W_BASIS, W_STRATEGY, W_COST,
  W_PREDICTOR, W_QUANT_BITS, W_CONNECTIVITY_HASH, W_BASE_HASH,
  W_OUTPUT_FLOATS_LO, W_OUTPUT_FLOATS_HI, W_SCRATCH_LO, W_SCRATCH_HI,
  W_SECTIONS, /* DMC_SECTION_COUNT words, each section's size (below 2^32) */
  W_COUNT = W_SECTIONS + DMC_SECTION_COUNT
};

DMCW_EXPORT int dmcw_info_words(void) { return W_COUNT; }

DMCW_EXPORT int dmcw_info(const void* data, uint32_t size, uint32_t* out) {
  dmc_info info;
  g_detail = NULL;
  dmc_result r = dmc_read_info(data, size, NULL, &info, &g_detail);
  if (r != DMC_OK) return r;
  uint32_t qb;
  memcpy(&qb, &info.quant_bits, 4);
  out[W_MAJOR] = info.bitstream_major;
  out[W_MINOR] = info.bitstream_minor;
  out[W_VERTICES] = info.vertex_count;
  out[W_TRIANGLES] = info.triangle_count;
  out[W_TARGETS] = info.target_count;
  out[W_BASIS] = info.basis_size;
  out[W_STRATEGY] = info.strategy;
  out[W_COST] = info.cost;
  out[W_PREDICTOR] = info.predictor;
  out[W_QUANT_BITS] = qb;
  out[W_CONNECTIVITY_HASH] = info.connectivity_hash;
  out[W_BASE_HASH] = info.base_hash;
  out[W_OUTPUT_FLOATS_LO] = (uint32_t)info.output_floats;
  out[W_OUTPUT_FLOATS_HI] = (uint32_t)(info.output_floats >> 32);
  out[W_SCRATCH_LO] = (uint32_t)info.scratch_bytes;
  out[W_SCRATCH_HI] = (uint32_t)(info.scratch_bytes >> 32);
  for (int i = 0; i < DMC_SECTION_COUNT; ++i) out[W_SECTIONS + i] = (uint32_t)info.section_bytes[i];
  return DMC_OK;
}

/* Decodes into |targets| (target_floats floats, from dmcw_info). The decoder
 * allocates its scratch with malloc and frees it before returning. When
 * |stage_ms| is not NULL it receives the time of each stage in milliseconds:
 * header, basis, traversal, entropy, prediction, reconstruction. */
DMCW_EXPORT int dmcw_decode(const void* data, uint32_t size, const uint32_t* indices, uint32_t index_count,
                            const float* base_positions, float* targets, uint32_t target_floats,
                            double* stage_ms) {
  dmc_decode_params p;
  dmc_decode_timing timing;
  memset(&p, 0, sizeof p);
  memset(&timing, 0, sizeof timing);
  if (stage_ms) p.timing = &timing;
  p.indices = indices;
  p.index_count = index_count;
  p.base_positions = base_positions;
  p.targets = targets;
  p.target_floats = target_floats;
  dmc_result r = dmc_decode(data, size, &p);
  g_detail = p.error_detail;
  if (stage_ms) {
    const uint64_t ns[6] = {timing.header_ns, timing.basis_ns, timing.traversal_ns,
                            timing.entropy_ns, timing.prediction_ns, timing.reconstruction_ns};
    for (int i = 0; i < 6; ++i) stage_ms[i] = (double)ns[i] / 1e6;
  }
  return r;
}

DMCW_EXPORT const char* dmcw_error_detail(void) { return g_detail ? g_detail : ""; }

DMCW_EXPORT const char* dmcw_result_string(int result) { return dmc_result_string((dmc_result)result); }

DMCW_EXPORT uint32_t dmcw_base_hash(const float* positions, uint32_t float_count) {
  return dmc_base_hash(positions, float_count);
}
