/*
 * dmc_decode.h - decoder for dmc streams (compressed glTF morph targets).
 *
 * A self-contained C interface: only <stddef.h> and <stdint.h>, no
 * allocation on behalf of the caller's outputs, no exceptions. The decoder is
 * safe for untrusted input: a hostile stream may decode to wrong geometry or
 * be rejected, but it never reads or writes out of bounds, and every count is
 * checked against the bytes that carry it and against dmc_limits before any
 * memory is reserved.
 *
 * Typical use:
 *   dmc_info info;
 *   if (dmc_read_info(stream, size, NULL, &info, &msg) != DMC_OK) fail(msg);
 *   float* targets = malloc(info.output_bytes);
 *   dmc_decode_params p = {0};
 *   p.indices = tri_indices; p.index_count = 3 * triangles;
 *   p.targets = targets; p.target_floats = info.output_floats;
 *   if (dmc_decode(stream, size, &p) != DMC_OK) fail(p.error_detail);
 *
 * The bitstream is specified in spec/bitstream.md of the dmc project.
 */
#ifndef DMC_DECODE_H
#define DMC_DECODE_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define DMC_VERSION_STRING "0.1.0"
/* Bitstream version written by this library; spec/bitstream.md has the same.
 * The decoder reads every 1.x and 2.x stream. */
#define DMC_BITSTREAM_MAJOR 2
#define DMC_BITSTREAM_MINOR 0

typedef enum dmc_result {
  DMC_OK = 0,
  DMC_ERR_INVALID_ARGUMENT = -1,     /* NULL pointer, bad size, bad limits */
  DMC_ERR_TRUNCATED = -2,            /* the stream ends before its data */
  DMC_ERR_BAD_MAGIC = -3,            /* not a dmc stream */
  DMC_ERR_UNSUPPORTED_VERSION = -4,  /* major version, or a later minor's feature, unknown to this decoder */
  DMC_ERR_CORRUPT = -5,              /* a field or coded value is invalid */
  DMC_ERR_LIMIT = -6,                /* a count exceeds dmc_limits */
  DMC_ERR_OUT_OF_MEMORY = -7,        /* scratch allocation failed */
  DMC_ERR_CONNECTIVITY_MISMATCH = -8,/* indices differ from the encoder's */
  DMC_ERR_BUFFER_TOO_SMALL = -9,     /* caller's output or scratch too small */
  DMC_ERR_TRAILING_DATA = -10,       /* bytes after the last section */
  DMC_ERR_BASE_MISMATCH = -11        /* base positions differ from the encoder's */
} dmc_result;

/* Caps applied before anything is allocated. dmc_default_limits() fills the
 * defaults; a caller may lower any of them (raising them is allowed too, but
 * the defaults already cover the format's intended range). */
typedef struct dmc_limits {
  uint32_t max_vertices;     /* default 1 << 24 */
  uint32_t max_triangles;    /* default 1 << 26 */
  uint32_t max_targets;      /* morph targets per stream, default 4096 */
  uint32_t max_basis_size;   /* PCA components, default 1024 */
  uint64_t max_output_bytes; /* float32 target bytes, default 1 << 32 */
  /* Reconstruction work (vertices * 3 * targets * basis) allowed per byte of
   * stream; bounds the time a small hostile stream can cost. Default 1 << 22. */
  uint64_t max_work_per_byte;
} dmc_limits;

void dmc_default_limits(dmc_limits* limits);

enum {
  DMC_SECTION_HEADER = 0,
  DMC_SECTION_AVERAGE = 1,
  DMC_SECTION_BASIS = 2,
  DMC_SECTION_FLAGS = 3,
  DMC_SECTION_RESIDUALS = 4,
  DMC_SECTION_COUNT = 5
};

typedef struct dmc_info {
  uint32_t bitstream_major;
  uint32_t bitstream_minor;
  uint32_t vertex_count;    /* V */
  uint32_t triangle_count;  /* triangles the encoder saw (3 indices each) */
  uint32_t target_count;    /* T morph targets = frames - 1 */
  uint32_t basis_size;      /* N PCA components */
  uint32_t strategy;        /* 0..3: gate selection S0..S3 (informational) */
  uint32_t cost;            /* 0 = length K_l, 1 = entropy K_e (informational) */
  uint32_t predictor;       /* 0 = parallelogram, 1 = geometry-guided (needs base) */
  float quant_bits;         /* k of Q = E(l) / 2^k (informational) */
  uint32_t connectivity_hash;
  uint32_t base_hash;       /* CRC-32 of the base positions, predictor 1 */
  uint64_t output_floats;   /* target_count * vertex_count * 3 */
  uint64_t output_bytes;    /* output_floats * 4 */
  uint64_t scratch_bytes;   /* working memory dmc_decode needs */
  uint64_t section_bytes[DMC_SECTION_COUNT];
} dmc_info;

/**
 * Parses and validates the stream header and section table.
 * Returns DMC_OK and fills |info|, or an error; |detail| (optional) receives a
 * static string naming the failed check.
 * |limits| may be NULL for dmc_default_limits().
 * Safe for untrusted input.
 */
dmc_result dmc_read_info(const void* data, size_t size, const dmc_limits* limits,
                         dmc_info* info, const char** detail);

/* Wall-clock time of each decoding stage, in nanoseconds (see dmc_decode). */
typedef struct dmc_decode_timing {
  uint64_t header_ns;          /* header, CRC and checks */
  uint64_t basis_ns;           /* average and basis sections */
  uint64_t traversal_ns;       /* adjacency, traversal and flags */
  uint64_t entropy_ns;         /* residual entropy decoding */
  uint64_t prediction_ns;      /* feature prediction */
  uint64_t reconstruction_ns;  /* targets = average + features x basis */
} dmc_decode_timing;

typedef struct dmc_decode_params {
  /* Triangle list the stream was encoded against (3 indices per triangle),
   * in the order the caller's mesh has them. Required. */
  const uint32_t* indices;
  size_t index_count;
  /* Base positions (vertex_count * 3 floats) exactly as the loader has them;
   * required when info.predictor is 1, ignored otherwise. */
  const float* base_positions;
  /* Output: target_count * vertex_count * 3 floats, target-major: target t,
   * vertex v, axis a at targets[(t * V + v) * 3 + a]. Displacements from the
   * base mesh, as glTF morph targets store them. */
  float* targets;
  uint64_t target_floats;
  /* Optional working memory of at least info.scratch_bytes, 16-byte aligned;
   * NULL lets the decoder allocate (and free) it with malloc. */
  void* scratch;
  size_t scratch_size;
  const dmc_limits* limits; /* NULL for defaults */
  /* Output: static string naming the failed check, or NULL on success. */
  const char* error_detail;
  /* Optional output: time per stage; NULL to skip the clock reads. */
  dmc_decode_timing* timing;
} dmc_decode_params;

/**
 * Decodes the morph targets of one dmc stream.
 * Returns DMC_OK, or an error code (see params->error_detail). On error the
 * contents of params->targets are unspecified.
 * Safe for untrusted input; may produce wrong geometry, never out-of-bounds
 * access.
 */
dmc_result dmc_decode(const void* data, size_t size, dmc_decode_params* params);

/* Output of dmc_decode_features: the factors the targets are made of, for a
 * caller that reconstructs them itself (for example in a vertex shader).
 * Every buffer is the caller's; sizes in floats. With V, T, N from
 * dmc_info:
 *   features[v * N + j]        (V * N)   coefficient j of vertex v
 *   basis[(3 * t + a) * N + j] (3T * N)  component j of target t, axis a
 *   average[3 * t + a]         (3T)
 * and dmc_decode's output is, in float32 with the products added in order
 * j = 0 .. N-1:
 *   targets[(t * V + v) * 3 + a] = average[3t + a] + sum_j features[v N + j] * basis[(3t + a) N + j]
 * Features are integers (|value| <= 2^24, exact in float32). A buffer may be
 * NULL only when its size would be 0. */
typedef struct dmc_features {
  float* features;
  uint64_t feature_floats;
  float* basis;
  uint64_t basis_floats;
  float* average;
  uint64_t average_floats;
} dmc_features;

/**
 * Decodes one stream to its factors instead of its targets: the same checks,
 * limits and error codes as dmc_decode, which it equals up to the
 * reconstruction; params->targets is not used. DMC_ERR_BUFFER_TOO_SMALL when
 * a buffer of |out| is smaller than the stream needs.
 */
dmc_result dmc_decode_features(const void* data, size_t size, dmc_decode_params* params,
                               dmc_features* out);

/** A short English description of |result|; never NULL. */
const char* dmc_result_string(dmc_result result);

/** Hash of a triangle index list, as stored in the stream header. */
uint32_t dmc_connectivity_hash(const uint32_t* indices, size_t index_count);

/** CRC-32 of base positions (their float32 bytes, little-endian). */
uint32_t dmc_base_hash(const float* positions, size_t float_count);

#ifdef __cplusplus
}
#endif

#endif /* DMC_DECODE_H */
