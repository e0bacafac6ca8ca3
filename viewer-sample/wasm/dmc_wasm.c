/*
 * dmc_wasm.c - a flat C interface over dmc_decode.h for JavaScript.
 *
 * The JS side cannot rely on struct layouts or 64-bit integers (BigInt), so
 * the wrapper passes only 32-bit values and pointers: dmcw_info writes the
 * header fields into a uint32 array, dmcw_decode and dmcw_decode_features
 * take the decoder's inputs as separate arguments, and dmcw_error_detail
 * returns the last detail string. dmcw_target_ranges gives the plugin's
 * bounds from the factors without the T x V x 3 targets (the GPU path never
 * holds them).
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

static void init_params(dmc_decode_params* p, dmc_decode_timing* timing, const uint32_t* indices,
                        uint32_t index_count, const float* base_positions, double* stage_ms) {
  memset(p, 0, sizeof *p);
  memset(timing, 0, sizeof *timing);
  if (stage_ms) p->timing = timing;
  p->indices = indices;
  p->index_count = index_count;
  p->base_positions = base_positions;
}

static int finish(dmc_result r, const dmc_decode_params* p, const dmc_decode_timing* timing, double* stage_ms) {
  g_detail = p->error_detail;
  if (stage_ms) {
    const uint64_t ns[6] = {timing->header_ns, timing->basis_ns, timing->traversal_ns,
                            timing->entropy_ns, timing->prediction_ns, timing->reconstruction_ns};
    for (int i = 0; i < 6; ++i) stage_ms[i] = (double)ns[i] / 1e6;
  }
  return r;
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
  init_params(&p, &timing, indices, index_count, base_positions, stage_ms);
  p.targets = targets;
  p.target_floats = target_floats;
  return finish(dmc_decode(data, size, &p), &p, &timing, stage_ms);
}

/* dmc_decode_features into the caller's features (V x N), basis (3T x N)
 * and average (3T); sizes in floats. Stage times as dmcw_decode's (the
 * reconstruction is not run). */
DMCW_EXPORT int dmcw_decode_features(const void* data, uint32_t size, const uint32_t* indices, uint32_t index_count,
                                     const float* base_positions, float* features, uint32_t feature_floats,
                                     float* basis, uint32_t basis_floats, float* average, uint32_t average_floats,
                                     double* stage_ms) {
  dmc_decode_params p;
  dmc_decode_timing timing;
  dmc_features f;
  init_params(&p, &timing, indices, index_count, base_positions, stage_ms);
  f.features = features;
  f.feature_floats = feature_floats;
  f.basis = basis;
  f.basis_floats = basis_floats;
  f.average = average;
  f.average_floats = average_floats;
  return finish(dmc_decode_features(data, size, &p, &f), &p, &timing, stage_ms);
}

/* Targets of vertices v0 .. v0+3 at once (vector lanes where the build has
 * them), each exactly as dmc_decode computes it: float32, the average
 * first, then the products in order j = 0 .. N-1, so the bounds equal those
 * the CPU path computes from the decoded targets. The three axes of a target
 * are independent chains, which keeps the adds from waiting on each other. */
typedef float dmcw_f4 __attribute__((vector_size(16)));

static void target_lanes(const dmcw_f4* c, const float* basis, const float* average, uint32_t N, dmcw_f4* out) {
  const float* bx = basis;
  const float* by = basis + N;
  const float* bz = basis + 2 * (size_t)N;
  dmcw_f4 x = (dmcw_f4){average[0], average[0], average[0], average[0]};
  dmcw_f4 y = (dmcw_f4){average[1], average[1], average[1], average[1]};
  dmcw_f4 z = (dmcw_f4){average[2], average[2], average[2], average[2]};
  for (uint32_t j = 0; j < N; ++j) {
    x = x + c[j] * bx[j];
    y = y + c[j] * by[j];
    z = z + c[j] * bz[j];
  }
  out[0] = x;
  out[1] = y;
  out[2] = z;
}

/* Folds one target value into a vertex's range (lo, hi): the box of 0 and
 * every value when |convex| (frame sequences), else the sum of each value's
 * range over the weights [w_lo, w_hi], in double as the plugin's CPU path. */
static void fold(double* lo, double* hi, float value, int convex, double w_lo, double w_hi) {
  const double x = value;
  if (convex) {
    if (x < *lo) *lo = x;
    if (x > *hi) *hi = x;
  } else {
    const double a = w_lo * x, b = w_hi * x;
    *lo += a < b ? a : b;
    *hi += a > b ? a : b;
  }
}

/* Per vertex, the range of its displacement over the weights: ranges[6v + a]
 * (low) and ranges[6v + 3 + a] (high), folded into what the caller passes
 * (zeros for a first stream; a later chunk's targets continue the fold).
 * |scratch| holds 4 * N floats. Returns 0, or -1 when a count overflows. */
DMCW_EXPORT int dmcw_target_ranges(const float* features, const float* basis, const float* average, uint32_t V,
                                   uint32_t T, uint32_t N, int convex, double w_lo, double w_hi, double* ranges,
                                   float* scratch) {
  if ((uint64_t)N * 4 > 0x3fffffffu || (uint64_t)T * 3 > 0x3fffffffu) return -1;
  dmcw_f4* c = (dmcw_f4*)scratch;
  for (uint32_t v0 = 0; v0 < V; v0 += 4) {
    const uint32_t lanes = V - v0 < 4 ? V - v0 : 4;
    for (uint32_t j = 0; j < N; ++j)
      for (uint32_t l = 0; l < 4; ++l) c[j][l] = l < lanes ? features[(size_t)(v0 + l) * N + j] : 0.0f;
    for (uint32_t t = 0; t < T; ++t) {
      dmcw_f4 xyz[3];
      target_lanes(c, basis + (size_t)3 * t * N, average + 3 * (size_t)t, N, xyz);
      for (uint32_t l = 0; l < lanes; ++l) {
        double* o = ranges + 6 * (size_t)(v0 + l);
        for (uint32_t a = 0; a < 3; ++a) fold(o + a, o + 3 + a, xyz[a][l], convex, w_lo, w_hi);
      }
    }
  }
  return 0;
}

DMCW_EXPORT const char* dmcw_error_detail(void) { return g_detail ? g_detail : ""; }

DMCW_EXPORT const char* dmcw_result_string(int result) { return dmc_result_string((dmc_result)result); }

DMCW_EXPORT uint32_t dmcw_base_hash(const float* positions, uint32_t float_count) {
  return dmc_base_hash(positions, float_count);
}
