// dmc_decode: header, average, basis, traversal with residuals, then the
// reconstruction. All memory comes from one arena sized from the header.
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <new>

#include "../common/arena.h"
#include "../common/byte_io.h"
#include "../common/crc32.h"
#include "../common/format.h"
#include "../common/int_coder.h"
#include "../common/mesh_adjacency.h"
#include "../common/prediction.h"
#include "../common/reconstruct.h"
#include "../common/residual_coder.h"
#include "../common/stream_header.h"
#include "../common/temporal_coder.h"
#include "../common/traversal.h"
#include "dmc/dmc_decode.h"

namespace dmc {
namespace {

struct Scratch {
  AdjacencyStorage adjacency;
  TraversalStorage traversal;
  int32_t* features;       // V x N
  int32_t* residuals;      // V x N, gate residuals (0 for gate-less vertices)
  float* features_f;       // V x N
  int32_t* average_int;    // 3T
  float* average;          // 3T
  int32_t* basis_int;      // 3T (one component at a time)
  float* basis;            // 3T x N
  float* basis_step;       // N
  uint8_t* basis_order;    // N
  uint8_t* offers;         // V
  uint32_t* means;         // N
  IntModel* seed_models;   // N
  ResidualModels* residual_models;
  TemporalModels* temporal;
};

Scratch reserve(Arena& a, const StreamHeader& h) {
  const uint64_t V = h.vertex_count, T3 = 3 * uint64_t(h.target_count), N = h.basis_size;
  Scratch s;
  // Without a basis nothing is traversed: no adjacency, whatever V (a short
  // stream may claim many vertices when every one is the average).
  s.adjacency = reserve_adjacency(a, N ? h.vertex_count : 0, N ? h.triangle_count : 0);
  s.traversal = reserve_traversal(a, N ? h.vertex_count : 0, N ? h.triangle_count : 0);
  s.features = a.alloc<int32_t>(V * N);
  s.residuals = a.alloc<int32_t>(V * N);
  s.features_f = a.alloc<float>(V * N);
  s.average_int = a.alloc<int32_t>(T3);
  s.average = a.alloc<float>(T3);
  s.basis_int = a.alloc<int32_t>(T3);
  s.basis = a.alloc<float>(T3 * N);
  s.basis_step = a.alloc<float>(N);
  s.basis_order = a.alloc<uint8_t>(N);
  s.offers = a.alloc<uint8_t>(N ? V : 0);
  s.means = a.alloc<uint32_t>(N);
  s.seed_models = a.alloc<IntModel>(N);
  s.residual_models = a.alloc<ResidualModels>(1);
  s.temporal = a.alloc<TemporalModels>(1);
  return s;
}

bool valid_step(float s) { return std::isfinite(s) && s > 0.0f && s < 1e30f; }

template <typename T>
void reset_models(T* models, size_t count) {
  for (size_t i = 0; i < count; ++i) new (&models[i]) T();
}

struct Error {
  dmc_result code = DMC_OK;
  const char* detail = nullptr;
  bool set(dmc_result c, const char* d) {
    if (code == DMC_OK) {
      code = c;
      detail = d;
    }
    return false;
  }
};

bool decode_average(const uint8_t* p, uint32_t size, uint32_t T3, Scratch& s, Error& err) {
  ByteReader r(p, size);
  float step = r.f32();
  uint8_t order = r.u8();
  if (!valid_step(step)) return err.set(DMC_ERR_CORRUPT, "average step is not a positive number");
  if (order > kMaxTemporalOrder) return err.set(DMC_ERR_CORRUPT, "unknown average predictor");
  RangeDecoder dec(r.cursor(), r.remaining());
  reset_models(s.temporal, 1);
  if (!decode_temporal(dec, *s.temporal, s.average_int, T3, order))
    return err.set(DMC_ERR_CORRUPT, "average value out of range");
  if (!dec.exhausted_exactly())
    return err.set(DMC_ERR_CORRUPT, "average section length does not match its data");
  for (uint32_t i = 0; i < T3; ++i) s.average[i] = float(s.average_int[i]) * step;
  return true;
}

bool decode_basis(const uint8_t* p, uint32_t size, uint32_t T3, uint32_t N, Scratch& s,
                  Error& err) {
  ByteReader r(p, size);
  for (uint32_t j = 0; j < N; ++j) {
    s.basis_step[j] = r.f32();
    s.basis_order[j] = r.u8();
    if (!valid_step(s.basis_step[j]))
      return err.set(DMC_ERR_CORRUPT, "basis step is not a positive number");
    if (s.basis_order[j] > kMaxTemporalOrder)
      return err.set(DMC_ERR_CORRUPT, "unknown basis predictor");
  }
  RangeDecoder dec(r.cursor(), r.remaining());
  reset_models(s.temporal, 1);
  for (uint32_t j = 0; j < N; ++j) {
    if (!decode_temporal(dec, *s.temporal, s.basis_int, T3, s.basis_order[j]))
      return err.set(DMC_ERR_CORRUPT, "basis value out of range");
    for (uint32_t i = 0; i < T3; ++i)
      s.basis[size_t(i) * N + j] = float(s.basis_int[i]) * s.basis_step[j];
  }
  if (!dec.exhausted_exactly())
    return err.set(DMC_ERR_CORRUPT, "basis section length does not match its data");
  return true;
}

// Decodes flags and residuals as the shared traversal meets them.
class FeatureDecoder {
 public:
  FeatureDecoder(const StreamHeader& h, Scratch& s, const float* base, RangeDecoder* flags,
                 RangeDecoder* residuals)
      : N_(h.basis_size),
        V_(h.vertex_count),
        s0_(h.strategy == kS0),
        geometric_(h.predictor == kPredGeometric),
        ref_bits_(reference_bits(h.vertex_count)),
        s_(s),
        base_(base),
        contexts_(*s.residual_models, s.means, h.basis_size),
        flags_(flags),
        res_(residuals) {
    reset_models(s.seed_models, N_);
    reset_models(s.residual_models, 1);
    for (uint32_t j = 0; j < N_; ++j) s.means[j] = 16;
    for (BitModel& m : flag_models_) m = BitModel();
    std::memset(s.offers, 0, h.vertex_count);
  }

  void seed(uint32_t v, const uint32_t* known, int n) {
    const int32_t* rows[2] = {n > 0 ? row(known[0]) : nullptr, n > 1 ? row(known[1]) : nullptr};
    if (n == 0 && res_->decode(s_.residual_models->reference)) {
      uint32_t ref = res_->decode_direct(ref_bits_);
      if (ref >= V_ || !s_.traversal.known[ref]) {
        bad_value_ = true;
        return;
      }
      rows[0] = row(ref);
      n = 1;
    }
    int32_t* out = row(v);
    int32_t* res = residual_row(v);
    for (uint32_t j = 0; j < N_; ++j) {
      store(out, j, seed_prediction(rows, n, j) + decode_int(*res_, s_.seed_models[j]));
      res[j] = 0;
    }
  }

  bool flag(const Gate& g) {
    if (s0_) return true;
    uint8_t& offers = s_.offers[g.v4];
    int bit = flags_->decode(flag_models_[offers < 2 ? offers : 2]);
    if (!bit && offers < 255) ++offers;
    return bit != 0;
  }

  void predict(const Gate& g) {
    const int32_t* a = row(g.v1);
    const int32_t* b = row(g.v2);
    const int32_t* c = row(g.v3);
    int32_t* out = row(g.v4);
    GateWeights w;
    if (geometric_)
      w = geometric_weights(base_ + 3 * size_t(g.v1), base_ + 3 * size_t(g.v2), base_ + 3 * size_t(g.v3),
                            base_ + 3 * size_t(g.v4));
    const int32_t* r1 = residual_row(g.v1);
    const int32_t* r2 = residual_row(g.v2);
    const int32_t* r3 = residual_row(g.v3);
    int32_t* res = residual_row(g.v4);
    contexts_.begin();
    for (uint32_t j = 0; j < N_; ++j) {
      int32_t r = decode_signed(*res_, contexts_.model(j, r1[j], r2[j], r3[j]),
                                contexts_.sign(j, r1[j], r2[j], r3[j]));
      store(out, j, gate_prediction(a, b, c, j, w) + r);
      res[j] = r;
      contexts_.absorb(j, r);
    }
  }

  bool failed() const { return bad_value_; }

 private:
  int32_t* row(uint32_t v) { return s_.features + size_t(v) * N_; }
  int32_t* residual_row(uint32_t v) { return s_.residuals + size_t(v) * N_; }
  void store(int32_t* out, uint32_t j, int64_t value) {
    if (value > kMaxCodedMagnitude || value < -kMaxCodedMagnitude) {
      bad_value_ = true;
      value = 0;
    }
    out[j] = int32_t(value);
  }

  uint32_t N_, V_;
  bool s0_, geometric_;
  int ref_bits_;
  Scratch& s_;
  const float* base_;
  ResidualContexts contexts_;
  RangeDecoder* flags_;
  RangeDecoder* res_;
  BitModel flag_models_[3];
  bool bad_value_ = false;
};

dmc_result finish(dmc_decode_params* p, const Error& e) {
  p->error_detail = e.detail;
  return e.code;
}

dmc_result decode_with_scratch(const uint8_t* data, const StreamHeader& h, Scratch& s,
                               dmc_decode_params* p) {
  Error err;
  const uint32_t V = h.vertex_count, T3 = 3 * h.target_count, N = h.basis_size;
  const uint8_t* sec[kSectionCount];
  const uint8_t* cursor = data + h.header_bytes;
  for (int i = 0; i < kSectionCount; ++i) {
    sec[i] = cursor;
    cursor += h.section_size[i];
  }
  if (!decode_average(sec[kAverage], h.section_size[kAverage], T3, s, err)) return finish(p, err);
  if (N > 0) {
    if (!decode_basis(sec[kBasis], h.section_size[kBasis], T3, N, s, err)) return finish(p, err);
    Adjacency adj;
    if (!build_adjacency(p->indices, h.triangle_count, V, s.adjacency, &adj)) {
      err.set(DMC_ERR_INVALID_ARGUMENT, "triangle index out of range");
      return finish(p, err);
    }
    RangeDecoder flags, residuals(sec[kResiduals], h.section_size[kResiduals]);
    if (h.strategy != kS0) flags.init(sec[kFlags], h.section_size[kFlags]);
    FeatureDecoder fd(h, s, p->base_positions, &flags, &residuals);
    Traversal<FeatureDecoder> walk(adj, s.traversal);
    walk.run(fd);
    if (fd.failed()) err.set(DMC_ERR_CORRUPT, "feature value out of range");
    else if (h.strategy != kS0 && !flags.exhausted_exactly())
      err.set(DMC_ERR_CORRUPT, "flag section length does not match its data");
    else if (!residuals.exhausted_exactly())
      err.set(DMC_ERR_CORRUPT, "residual section length does not match its data");
    if (err.code != DMC_OK) return finish(p, err);
    for (uint64_t i = 0; i < uint64_t(V) * N; ++i) s.features_f[i] = float(s.features[i]);
  }
  reconstruct_targets(V, h.target_count, N, s.features_f, s.basis, s.average, p->targets);
  return finish(p, err);
}

dmc_limits limits_or_default(const dmc_limits* l) {
  dmc_limits d;
  if (l) return *l;
  dmc_default_limits(&d);
  return d;
}

}  // namespace

uint64_t decoder_scratch_bytes(const StreamHeader& h) {
  Arena sizing;
  reserve(sizing, h);
  return sizing.used() + 16;
}

}  // namespace dmc

using namespace dmc;

extern "C" {

void dmc_default_limits(dmc_limits* l) {
  if (!l) return;
  l->max_vertices = 1u << 24;
  l->max_triangles = 1u << 26;
  l->max_targets = 4096;
  l->max_basis_size = 1024;
  l->max_output_bytes = uint64_t(1) << 32;
  l->max_work_per_byte = uint64_t(1) << 22;
}

uint32_t dmc_base_hash(const float* positions, size_t count) {
  uint32_t crc = 0;
  uint8_t bytes[256];
  size_t fill = 0;
  for (size_t i = 0; i < count; ++i) {
    uint32_t bits;
    std::memcpy(&bits, &positions[i], 4);
    for (int b = 0; b < 4; ++b) bytes[fill++] = uint8_t(bits >> (8 * b));
    if (fill == sizeof bytes) {
      crc = crc32_update(crc, bytes, fill);
      fill = 0;
    }
  }
  return crc32_update(crc, bytes, fill);
}

uint32_t dmc_connectivity_hash(const uint32_t* indices, size_t count) {
  // FNV-1a over the little-endian bytes of each index.
  uint32_t h = 2166136261u;
  for (size_t i = 0; i < count; ++i) {
    uint32_t v = indices[i];
    for (int b = 0; b < 4; ++b) {
      h ^= (v >> (8 * b)) & 0xFF;
      h *= 16777619u;
    }
  }
  return h;
}

dmc_result dmc_read_info(const void* data, size_t size, const dmc_limits* limits, dmc_info* info,
                         const char** detail) {
  if (detail) *detail = nullptr;
  if (!data || !info) {
    if (detail) *detail = "null argument";
    return DMC_ERR_INVALID_ARGUMENT;
  }
  StreamHeader h;
  ParseResult r = parse_header(static_cast<const uint8_t*>(data), size, limits_or_default(limits), &h);
  if (r.code != DMC_OK) {
    if (detail) *detail = r.detail;
    return r.code;
  }
  std::memset(info, 0, sizeof(*info));
  info->bitstream_major = h.major;
  info->bitstream_minor = h.minor;
  info->vertex_count = h.vertex_count;
  info->triangle_count = h.triangle_count;
  info->target_count = h.target_count;
  info->basis_size = h.basis_size;
  info->strategy = h.strategy;
  info->cost = h.cost;
  info->predictor = h.predictor;
  info->quant_bits = float(h.quant_bits_q8) / 256.0f;
  info->connectivity_hash = h.connectivity_hash;
  info->base_hash = h.base_hash;
  info->output_floats = uint64_t(h.vertex_count) * h.target_count * 3;
  info->output_bytes = info->output_floats * 4;
  info->scratch_bytes = decoder_scratch_bytes(h);
  info->section_bytes[DMC_SECTION_HEADER] = h.header_bytes;
  for (int i = 0; i < kSectionCount; ++i) info->section_bytes[i + 1] = h.section_size[i];
  return DMC_OK;
}

dmc_result dmc_decode(const void* data, size_t size, dmc_decode_params* p) {
  if (!p) return DMC_ERR_INVALID_ARGUMENT;
  p->error_detail = nullptr;
  if (!data) {
    p->error_detail = "null stream";
    return DMC_ERR_INVALID_ARGUMENT;
  }
  StreamHeader h;
  const uint8_t* bytes = static_cast<const uint8_t*>(data);
  ParseResult r = parse_header(bytes, size, limits_or_default(p->limits), &h);
  if (r.code != DMC_OK) {
    p->error_detail = r.detail;
    return r.code;
  }
  uint64_t out_floats = uint64_t(h.vertex_count) * h.target_count * 3;
  if (!p->targets || p->target_floats < out_floats) {
    p->error_detail = "target buffer missing or too small";
    return DMC_ERR_BUFFER_TOO_SMALL;
  }
  if (h.basis_size > 0) {
    if ((h.triangle_count > 0 && !p->indices) || p->index_count != uint64_t(h.triangle_count) * 3) {
      p->error_detail = "index count differs from the encoder's";
      return DMC_ERR_CONNECTIVITY_MISMATCH;
    }
    if (dmc_connectivity_hash(p->indices, p->index_count) != h.connectivity_hash) {
      p->error_detail = "indices differ from the encoder's";
      return DMC_ERR_CONNECTIVITY_MISMATCH;
    }
    if (h.predictor == kPredGeometric) {
      if (!p->base_positions) {
        p->error_detail = "stream needs the base positions";
        return DMC_ERR_INVALID_ARGUMENT;
      }
      if (dmc_base_hash(p->base_positions, size_t(h.vertex_count) * 3) != h.base_hash) {
        p->error_detail = "base positions differ from the encoder's";
        return DMC_ERR_BASE_MISMATCH;
      }
    }
  }
  uint64_t need = decoder_scratch_bytes(h);
  void* block = p->scratch;
  bool owned = false;
  if (block) {
    if (p->scratch_size < need || (reinterpret_cast<uintptr_t>(block) & 15)) {
      p->error_detail = "scratch buffer too small or misaligned";
      return DMC_ERR_BUFFER_TOO_SMALL;
    }
  } else {
    if (need > SIZE_MAX) {
      p->error_detail = "scratch larger than the address space";
      return DMC_ERR_OUT_OF_MEMORY;
    }
    block = std::malloc(size_t(need));
    if (!block) {
      p->error_detail = "cannot allocate decoder scratch";
      return DMC_ERR_OUT_OF_MEMORY;
    }
    owned = true;
  }
  Arena arena(block, size_t(need));
  Scratch s = reserve(arena, h);
  dmc_result result = decode_with_scratch(bytes, h, s, p);
  arena.release();
  if (owned) std::free(block);
  return result;
}

const char* dmc_result_string(dmc_result r) {
  switch (r) {
    case DMC_OK: return "ok";
    case DMC_ERR_INVALID_ARGUMENT: return "invalid argument";
    case DMC_ERR_TRUNCATED: return "truncated stream";
    case DMC_ERR_BAD_MAGIC: return "not a dmc stream";
    case DMC_ERR_UNSUPPORTED_VERSION: return "unsupported bitstream version";
    case DMC_ERR_CORRUPT: return "corrupt stream";
    case DMC_ERR_LIMIT: return "stream exceeds decoder limits";
    case DMC_ERR_OUT_OF_MEMORY: return "out of memory";
    case DMC_ERR_CONNECTIVITY_MISMATCH: return "connectivity does not match the stream";
    case DMC_ERR_BUFFER_TOO_SMALL: return "buffer too small";
    case DMC_ERR_TRAILING_DATA: return "trailing data after the stream";
    case DMC_ERR_BASE_MISMATCH: return "base positions do not match the stream";
  }
  return "unknown error";
}

}  // extern "C"
