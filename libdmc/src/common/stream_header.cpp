#include "stream_header.h"

#include <cstring>

#include "byte_io.h"
#include "crc32.h"
#include "format.h"

namespace dmc {

namespace {

ParseResult fail(dmc_result code, const char* detail) { return {code, detail}; }

// A section holding |decisions| coded binary decisions must have bytes for
// them at the models' highest certainty.
bool holds(uint64_t section_bytes, uint64_t decisions) {
  return decisions <= kMaxDecisionsPerByte * (section_bytes + kCoderSlackBytes);
}

// The same for a 2.x rANS body, which is at least its 4-byte state and a
// whole number of 16-bit words.
bool holds2(uint64_t body_bytes, uint64_t symbols) {
  return symbols <= kMaxSymbolsPerByte * (body_bytes + kCoderSlackBytes);
}
bool rans_body(uint64_t body_bytes) { return body_bytes >= 4 && body_bytes % 2 == 0; }

ParseResult section_rules_v1(const StreamHeader* h);
ParseResult section_rules_v2(const StreamHeader* h);

// a * b, or UINT64_MAX when it does not fit: a caller may raise the limits
// far enough for the products below to overflow.
uint64_t saturating_mul(uint64_t a, uint64_t b) {
  return b != 0 && a > UINT64_MAX / b ? UINT64_MAX : a * b;
}

// Slots (3M) and gate codes (6M) are 32-bit in the traversal, whatever limit
// the caller sets.
constexpr uint64_t kMaxTrianglesEver = (UINT32_MAX - 1) / 6;

}  // namespace

ParseResult parse_header(const uint8_t* data, size_t size, const dmc_limits& lim,
                         StreamHeader* h) {
  if (size < 4) return fail(DMC_ERR_TRUNCATED, "stream shorter than its magic");
  if (std::memcmp(data, kMagic, 4) != 0) return fail(DMC_ERR_BAD_MAGIC, "magic is not 'DMCF'");
  if (size < kFixedHeaderBytes) return fail(DMC_ERR_TRUNCATED, "stream shorter than its header");
  ByteReader r(data + 4, size - 4);
  h->major = r.u8();
  h->minor = r.u8();
  if (h->major != kMajor && h->major != kMajorV1)
    return fail(DMC_ERR_UNSUPPORTED_VERSION, "unknown major version");
  h->flags = r.u8();
  h->strategy = r.u8();
  h->cost = r.u8();
  h->predictor = r.u8();
  h->quant_bits_q8 = int16_t(r.u16());
  h->connectivity_hash = r.u32();
  h->base_hash = r.u32();
  h->crc = r.u32();
  if (h->major == kMajorV1) {
    if (h->flags != 0) return fail(DMC_ERR_CORRUPT, "reserved header flags are set");
    if (h->strategy > kS3) return fail(DMC_ERR_CORRUPT, "unknown gate strategy");
    if (h->cost > kCostEntropy) return fail(DMC_ERR_CORRUPT, "unknown gate cost");
    if (h->predictor > kPredGeometric)
      return fail(DMC_ERR_UNSUPPORTED_VERSION, "predictor unknown to this decoder");
  } else if (h->flags != 0 || h->strategy > kS3 || h->cost > kCostEntropy || h->predictor > kPredGeometric) {
    // 2.x: a value this version does not define is a later minor's feature
    // when the stream says it is of a later minor, and damage otherwise.
    if (h->minor > kMinor)
      return fail(DMC_ERR_UNSUPPORTED_VERSION, "header field value of a later minor version");
    return fail(DMC_ERR_CORRUPT, "header field value undefined in version 2.0");
  }
  h->vertex_count = r.varint();
  h->triangle_count = r.varint();
  h->target_count = r.varint();
  h->basis_size = r.varint();
  for (uint32_t& s : h->section_size) s = r.varint();
  if (!r.ok()) return fail(DMC_ERR_TRUNCATED, "header ends inside its counts");
  h->header_bytes = size_t(r.cursor() - data);

  const uint64_t V = h->vertex_count, M = h->triangle_count, T = h->target_count,
                 N = h->basis_size;
  if (V > lim.max_vertices) return fail(DMC_ERR_LIMIT, "vertex count above limit");
  if (M > lim.max_triangles || M > kMaxTrianglesEver) return fail(DMC_ERR_LIMIT, "triangle count above limit");
  if (T > lim.max_targets) return fail(DMC_ERR_LIMIT, "target count above limit");
  if (N > lim.max_basis_size) return fail(DMC_ERR_LIMIT, "basis size above limit");
  const uint64_t output = saturating_mul(V * T, 12);  // V, T < 2^32
  if (output == UINT64_MAX || output > lim.max_output_bytes)
    return fail(DMC_ERR_LIMIT, "output size above limit");
  const uint64_t work = saturating_mul(saturating_mul(V * T, 3), N);
  const uint64_t allowed = saturating_mul(lim.max_work_per_byte, uint64_t(size));
  if (work == UINT64_MAX || work > allowed)
    return fail(DMC_ERR_LIMIT, "reconstruction work too large for the stream size");
  // The counts after every cap (spec section 3: a stream above a cap is
  // DMC_ERR_LIMIT whatever else is wrong with it).
  if (T == 0) return fail(DMC_ERR_CORRUPT, "stream has no targets");
  if (N > 3 * T) return fail(DMC_ERR_CORRUPT, "basis size exceeds 3 x targets");
  if (V == 0 && N > 0) return fail(DMC_ERR_CORRUPT, "basis without vertices");
  if (h->major >= 2 && N > kMaxBasisV2) return fail(DMC_ERR_CORRUPT, "basis size above 65535");

  uint64_t total = 0;
  for (uint32_t s : h->section_size) total += s;
  uint64_t rest = size - h->header_bytes;
  if (total > rest) return fail(DMC_ERR_TRUNCATED, "sections extend past the end of the stream");
  if (total < rest) return fail(DMC_ERR_TRAILING_DATA, "bytes after the last section");

#ifndef DMC_FUZZING_SKIP_CRC
  if (stream_crc(data, size, kCrcOffset) != h->crc)
    return fail(DMC_ERR_CORRUPT, "checksum mismatch: the stream is damaged");
#endif

  return h->major == kMajorV1 ? section_rules_v1(h) : section_rules_v2(h);
}

namespace {

ParseResult section_rules_v1(const StreamHeader* h) {
  const uint64_t V = h->vertex_count, T = h->target_count, N = h->basis_size;
  const uint32_t* sz = h->section_size;
  if (sz[kAverage] < 5) return fail(DMC_ERR_CORRUPT, "average section too short");
  if (!holds(sz[kAverage] - 5, 3 * T))
    return fail(DMC_ERR_CORRUPT, "average section too short for its values");
  if (N == 0) {
    if (sz[kBasis] || sz[kFlags] || sz[kResiduals])
      return fail(DMC_ERR_CORRUPT, "sections present without a basis");
    return {DMC_OK, nullptr};
  }
  if (sz[kBasis] < 5 * N) return fail(DMC_ERR_CORRUPT, "basis section too short");
  if (!holds(sz[kBasis] - 5 * N, 3 * T * N))
    return fail(DMC_ERR_CORRUPT, "basis section too short for its values");
  if (!holds(sz[kResiduals], V * N))
    return fail(DMC_ERR_CORRUPT, "residual section too short for its values");
  if (h->strategy == kS0 && sz[kFlags] != 0)
    return fail(DMC_ERR_CORRUPT, "flags present for the fixed traversal");
  if (h->strategy != kS0 && sz[kFlags] == 0)
    return fail(DMC_ERR_CORRUPT, "flags missing for an optimised traversal");
  return {DMC_OK, nullptr};
}

ParseResult section_rules_v2(const StreamHeader* h) {
  const uint64_t V = h->vertex_count, T = h->target_count, N = h->basis_size;
  const uint32_t* sz = h->section_size;
  if (sz[kAverage] < 5 || !rans_body(sz[kAverage] - 5))
    return fail(DMC_ERR_CORRUPT, "average section too short or of odd length");
  if (!holds2(sz[kAverage] - 5, 3 * T))
    return fail(DMC_ERR_CORRUPT, "average section too short for its values");
  if (N == 0) {
    if (sz[kBasis] || sz[kFlags] || sz[kResiduals])
      return fail(DMC_ERR_CORRUPT, "sections present without a basis");
    return {DMC_OK, nullptr};
  }
  if (sz[kBasis] < 5 * N || !rans_body(sz[kBasis] - 5 * N))
    return fail(DMC_ERR_CORRUPT, "basis section too short or of odd length");
  if (!holds2(sz[kBasis] - 5 * N, 3 * T * N))
    return fail(DMC_ERR_CORRUPT, "basis section too short for its values");
  if (!rans_body(sz[kResiduals])) return fail(DMC_ERR_CORRUPT, "residual section too short or of odd length");
  if (!holds2(sz[kResiduals], V)) return fail(DMC_ERR_CORRUPT, "residual section too short for its vertices");
  if (h->strategy == kS0 && sz[kFlags] != 0)
    return fail(DMC_ERR_CORRUPT, "flags present for the fixed traversal");
  if (h->strategy != kS0 && !rans_body(sz[kFlags]))
    return fail(DMC_ERR_CORRUPT, "flags missing or of odd length for an optimised traversal");
  return {DMC_OK, nullptr};
}

}  // namespace

void write_header(const StreamHeader& h, std::vector<uint8_t>& out) {
  out.insert(out.end(), kMagic, kMagic + 4);
  put_u8(out, h.major);
  put_u8(out, h.minor);
  put_u8(out, h.flags);
  put_u8(out, h.strategy);
  put_u8(out, h.cost);
  put_u8(out, h.predictor);
  put_u16(out, uint16_t(h.quant_bits_q8));
  put_u32(out, h.connectivity_hash);
  put_u32(out, h.base_hash);
  put_u32(out, 0);
  put_varint(out, h.vertex_count);
  put_varint(out, h.triangle_count);
  put_varint(out, h.target_count);
  put_varint(out, h.basis_size);
  for (uint32_t s : h.section_size) put_varint(out, s);
}

}  // namespace dmc

namespace dmc {

void seal_stream(std::vector<uint8_t>& s) {
  uint32_t c = stream_crc(s.data(), s.size(), kCrcOffset);
  for (int i = 0; i < 4; ++i) s[kCrcOffset + i] = uint8_t(c >> (8 * i));
}

}  // namespace dmc
