// dmc_decode: header, average, basis, traversal with residuals, then the
// reconstruction. All memory comes from one arena sized from the header.
#include <chrono>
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
#include "../common/rans_coder.h"
#include "../common/reconstruct.h"
#include "../common/residual_coder.h"
#include "../common/stream_header.h"
#include "../common/temporal_coder.h"
#include "../common/traversal.h"
#include "dmc/dmc_decode.h"

namespace dmc {
namespace {

struct Event;

struct Scratch {
  AdjacencyStorage adjacency;
  TraversalStorage traversal;
  int32_t* features;       // V x N
  int32_t* residuals;      // V x N, gate residuals (0 for gate-less vertices)
  float* packed;           // features as floats in the kernel's blocks (reconstruct.h)
  struct Event* events;    // V, in traversal order
  uint32_t* order;         // V: when each vertex is reached
  int32_t* average_int;    // 3T
  float* average;          // 3T
  int32_t* basis_int;      // 3T (one component at a time)
  float* basis;            // 3T x N
  float* basis_step;       // N
  uint8_t* basis_order;    // N
  uint8_t* offers;         // V
  uint32_t* means;         // N
  IntModel* seed_models;   // N (1.x)
  ResidualModels* residual_models;
  TemporalModels* temporal;
  // 2.x
  uint32_t* counts;        // V: coded components per vertex
  SymbolModel* seed_tokens;  // N
  BitModel* seed_signs;      // N
  ResidualModels2* residual_models2;
  TemporalModels2* temporal2;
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
  s.packed = a.alloc<float>(packed_features_floats(h.vertex_count, h.basis_size));
  s.events = a.alloc<Event>(N ? V : 0);
  s.order = a.alloc<uint32_t>(N ? V : 0);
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
  const bool v2 = h.major >= 2;
  s.counts = a.alloc<uint32_t>(v2 && N ? V : 0);
  s.seed_tokens = a.alloc<SymbolModel>(v2 ? N : 0);
  s.seed_signs = a.alloc<BitModel>(v2 ? N : 0);
  s.residual_models2 = a.alloc<ResidualModels2>(v2 ? 1 : 0);
  s.temporal2 = a.alloc<TemporalModels2>(v2 ? 1 : 0);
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

// The 2.x sections: the same layout with rANS bodies.
bool decode_average2(const uint8_t* p, uint32_t size, uint32_t T3, Scratch& s, Error& err) {
  ByteReader r(p, size);
  float step = r.f32();
  uint8_t order = r.u8();
  if (!valid_step(step)) return err.set(DMC_ERR_CORRUPT, "average step is not a positive number");
  if (order > kMaxTemporalOrder) return err.set(DMC_ERR_CORRUPT, "unknown average predictor");
  RansDecoder dec(r.cursor(), r.remaining());
  reset_models(s.temporal2, 1);
  if (!decode_temporal2(dec, *s.temporal2, s.average_int, T3, order))
    return err.set(DMC_ERR_CORRUPT, "average value out of range");
  if (!dec.exhausted_exactly())
    return err.set(DMC_ERR_CORRUPT, "average section length does not match its data");
  for (uint32_t i = 0; i < T3; ++i) s.average[i] = float(s.average_int[i]) * step;
  return true;
}

bool decode_basis(const uint8_t* p, uint32_t size, uint32_t T3, uint32_t N, bool v2, Scratch& s, Error& err) {
  ByteReader r(p, size);
  for (uint32_t j = 0; j < N; ++j) {
    s.basis_step[j] = r.f32();
    s.basis_order[j] = r.u8();
    if (!valid_step(s.basis_step[j]))
      return err.set(DMC_ERR_CORRUPT, "basis step is not a positive number");
    if (s.basis_order[j] > kMaxTemporalOrder)
      return err.set(DMC_ERR_CORRUPT, "unknown basis predictor");
  }
  RangeDecoder dec;
  RansDecoder dec2;
  if (v2) {
    dec2.init(r.cursor(), r.remaining());
    reset_models(s.temporal2, 1);
  } else {
    dec.init(r.cursor(), r.remaining());
    reset_models(s.temporal, 1);
  }
  for (uint32_t j = 0; j < N; ++j) {
    const bool ok = v2 ? decode_temporal2(dec2, *s.temporal2, s.basis_int, T3, s.basis_order[j])
                       : decode_temporal(dec, *s.temporal, s.basis_int, T3, s.basis_order[j]);
    if (!ok) return err.set(DMC_ERR_CORRUPT, "basis value out of range");
    for (uint32_t i = 0; i < T3; ++i)
      s.basis[size_t(i) * N + j] = float(s.basis_int[i]) * s.basis_step[j];
  }
  if (!(v2 ? dec2.exhausted_exactly() : dec.exhausted_exactly()))
    return err.set(DMC_ERR_CORRUPT, "basis section length does not match its data");
  return true;
}

// One vertex as the traversal reaches it: a gate prediction from v1, v2, v3
// with weights, or a gate-less vertex predicted from n known vertices.
struct Event {
  uint32_t v, a, b, c;
  int16_t wa, wb;
  uint8_t gate, n;
};

// Stage A: the traversal with its flags. It depends on the connectivity and
// the flags only, never on feature values, so it runs first and records the
// order in which vertices are reached.
class TraversalRecorder {
 public:
  TraversalRecorder(const StreamHeader& h, Scratch& s, const float* base, RangeDecoder* flags, RansDecoder* flags2)
      : s0_(h.strategy == kS0),
        geometric_(h.predictor == kPredGeometric),
        v2_(h.major >= 2),
        s_(s),
        base_(base),
        flags_(flags),
        flags2_(flags2) {
    for (BitModel& m : flag_models_) m = BitModel();
    std::memset(s.offers, 0, h.vertex_count);
  }

  void seed(uint32_t v, const uint32_t* known, int n) {
    push(Event{v, n > 0 ? known[0] : 0, n > 1 ? known[1] : 0, 0, int16_t(kWeightOne), int16_t(kWeightOne), 0,
               uint8_t(n)});
  }

  bool flag(const Gate& g) {
    if (s0_) return true;
    uint8_t& offers = s_.offers[g.v4];
    BitModel& m = flag_models_[offers < 2 ? offers : 2];
    int bit = v2_ ? flags2_->bit(m) : flags_->decode(m);
    if (!bit && offers < 255) ++offers;
    return bit != 0;
  }

  void predict(const Gate& g) {
    GateWeights w;
    if (geometric_)
      w = geometric_weights(base_ + 3 * size_t(g.v1), base_ + 3 * size_t(g.v2), base_ + 3 * size_t(g.v3),
                            base_ + 3 * size_t(g.v4));
    push(Event{g.v4, g.v1, g.v2, g.v3, int16_t(w.a), int16_t(w.b), 1, 3});
  }

  bool failed() const { return false; }
  uint32_t count() const { return count_; }

 private:
  void push(const Event& e) {
    s_.order[e.v] = count_;
    s_.events[count_++] = e;
  }

  bool s0_, geometric_, v2_;
  Scratch& s_;
  const float* base_;
  RangeDecoder* flags_;
  RansDecoder* flags2_;
  BitModel flag_models_[3];
  uint32_t count_ = 0;
};

// Stage B: every residual, in traversal order, into s.residuals (gates) or,
// for gate-less vertices, into s.features until stage C adds the prediction.
bool decode_residuals(const StreamHeader& h, Scratch& s, uint32_t events, RangeDecoder& dec, Error& err) {
  const uint32_t N = h.basis_size, V = h.vertex_count;
  const int ref_bits = reference_bits(V);
  reset_models(s.seed_models, N);
  reset_models(s.residual_models, 1);
  for (uint32_t j = 0; j < N; ++j) s.means[j] = 16;
  for (uint32_t i = 0; i < events; ++i) {
    Event& e = s.events[i];
    int32_t* res = s.residuals + size_t(e.v) * N;
    if (!e.gate) {
      if (e.n == 0 && dec.decode(s.residual_models->reference)) {
        uint32_t ref = dec.decode_direct(ref_bits);
        if (ref >= V || s.order[ref] >= i) return err.set(DMC_ERR_CORRUPT, "reference vertex not yet decoded");
        e.a = ref;
        e.n = 1;
      }
      int32_t* out = s.features + size_t(e.v) * N;
      for (uint32_t j = 0; j < N; ++j) {
        out[j] = decode_int(dec, s.seed_models[j]);
        res[j] = 0;
      }
      continue;
    }
    decode_gate_residuals(dec, *s.residual_models, s.means, s.residuals + size_t(e.a) * N,
                          s.residuals + size_t(e.b) * N, s.residuals + size_t(e.c) * N, res, N);
  }
  return true;
}

// Stage B of 2.x: a component count per gate vertex, then its coded
// components.
bool decode_residuals2(const StreamHeader& h, Scratch& s, uint32_t events, RansDecoder& dec, Error& err) {
  const uint32_t N = h.basis_size, V = h.vertex_count;
  const int ref_bits = reference_bits(V);
  reset_models(s.seed_tokens, N);
  reset_models(s.seed_signs, N);
  reset_models(s.residual_models2, 1);
  ResidualModels2& m = *s.residual_models2;
  for (uint32_t j = 0; j < N; ++j) s.means[j] = 16;
  bool bad = false;
  for (uint32_t i = 0; i < events; ++i) {
    Event& e = s.events[i];
    int32_t* res = s.residuals + size_t(e.v) * N;
    if (!e.gate) {
      if (e.n == 0 && dec.bit(m.reference)) {
        uint32_t ref = ref_bits > 16 ? dec.raw(ref_bits - 16) << 16 : 0;
        ref |= dec.raw(ref_bits > 16 ? 16 : ref_bits);
        if (ref >= V || s.order[ref] >= i) return err.set(DMC_ERR_CORRUPT, "reference vertex not yet decoded");
        e.a = ref;
        e.n = 1;
      }
      int32_t* out = s.features + size_t(e.v) * N;
      for (uint32_t j = 0; j < N; ++j) {
        out[j] = get_token_int(dec, s.seed_tokens[j], s.seed_signs[j], bad);
        res[j] = 0;
      }
      s.counts[e.v] = 0;
      continue;
    }
    const uint32_t predicted = count_prediction(s.counts[e.a], s.counts[e.b], s.counts[e.c]);
    const int c = count_class(predicted);
    const int64_t groups = int64_t(predicted) + get_token_int(dec, m.count[c], m.count_sign[c], bad);
    if (groups < 0 || groups > (N + kCountGroup - 1) / kCountGroup)
      return err.set(DMC_ERR_CORRUPT, "component group count outside 0 .. ceil(N / 8)");
    const uint32_t count = coded_components(uint32_t(groups), N);
    s.counts[e.v] = uint32_t(groups);
    decode_gate_residuals2(dec, m, s.means, s.residuals + size_t(e.a) * N, s.residuals + size_t(e.b) * N,
                           s.residuals + size_t(e.c) * N, res, count, N, bad);
  }
  if (bad) return err.set(DMC_ERR_CORRUPT, "residual exponent above 26");
  return true;
}

// Stage C: feature vectors from predictions and residuals.
// Every stored feature stays within [-2^24, 2^24] (a value outside marks the
// stream corrupt and is clamped), so the parallelogram sum of three of them
// plus a residual (below 2^27) fits 32 bits and the loops vectorise.
constexpr int32_t kFeatureMax = int32_t(kMaxCodedMagnitude);
inline int32_t clamp_feature(int32_t v, uint32_t& bad) {
  bad |= uint32_t(v + kFeatureMax) > uint32_t(2 * kFeatureMax);
  return v < -kFeatureMax ? -kFeatureMax : (v > kFeatureMax ? kFeatureMax : v);
}

void predict_parallelogram(const int32_t* c1, const int32_t* c2, const int32_t* c3, const int32_t* res, int32_t* out,
                           uint32_t N, uint32_t& bad) {
  for (uint32_t j = 0; j < N; ++j) out[j] = clamp_feature(c1[j] + c2[j] - c3[j] + res[j], bad);
}

void predict_weighted(const int32_t* c1, const int32_t* c2, const int32_t* c3, const int32_t* res, GateWeights w,
                      int32_t* out, uint32_t N, uint32_t& bad) {
  for (uint32_t j = 0; j < N; ++j)
    out[j] = clamp_feature(int32_t(gate_prediction(c1, c2, c3, j, w) + res[j]), bad);
}

bool predict_features(const StreamHeader& h, Scratch& s, uint32_t events, Error& err) {
  const uint32_t N = h.basis_size;
  uint32_t bad = 0;
  for (uint32_t i = 0; i < events; ++i) {
    const Event& e = s.events[i];
    int32_t* out = s.features + size_t(e.v) * N;
    if (!e.gate) {
      const int32_t* rows[2] = {s.features + size_t(e.a) * N, s.features + size_t(e.b) * N};
      for (uint32_t j = 0; j < N; ++j) out[j] = clamp_feature(int32_t(seed_prediction(rows, e.n, j) + out[j]), bad);
      continue;
    }
    const int32_t* c1 = s.features + size_t(e.a) * N;
    const int32_t* c2 = s.features + size_t(e.b) * N;
    const int32_t* c3 = s.features + size_t(e.c) * N;
    const int32_t* res = s.residuals + size_t(e.v) * N;
    if (e.wa == kWeightOne && e.wb == kWeightOne) {
      predict_parallelogram(c1, c2, c3, res, out, N, bad);
    } else {
      GateWeights w;
      w.a = e.wa;
      w.b = e.wb;
      predict_weighted(c1, c2, c3, res, w, out, N, bad);
    }
  }
  if (bad) return err.set(DMC_ERR_CORRUPT, "feature value out of range");
  return true;
}

// Stage times for dmc_decode_timing; silent when no timing is wanted.
class Clock {
 public:
  explicit Clock(bool on) : on_(on) {
    if (on_) t_ = std::chrono::steady_clock::now();
  }
  void lap(uint64_t* ns) {
    if (!on_) return;
    auto now = std::chrono::steady_clock::now();
    *ns = uint64_t(std::chrono::duration_cast<std::chrono::nanoseconds>(now - t_).count());
    t_ = now;
  }

 private:
  bool on_;
  std::chrono::steady_clock::time_point t_;
};

dmc_result finish(dmc_decode_params* p, const Error& e) {
  p->error_detail = e.detail;
  return e.code;
}

// Features, basis and average to the caller's buffers (dmc_decode_features).
void copy_factors(const StreamHeader& h, const Scratch& s, dmc_features* f) {
  const size_t V = h.vertex_count, T3 = 3 * size_t(h.target_count), N = h.basis_size;
  for (size_t i = 0; i < V * N; ++i) f->features[i] = float(s.features[i]);
  if (N) std::memcpy(f->basis, s.basis, T3 * N * sizeof(float));
  std::memcpy(f->average, s.average, T3 * sizeof(float));
}

dmc_result decode_with_scratch(const uint8_t* data, const StreamHeader& h, Scratch& s,
                               dmc_decode_params* p, dmc_features* factors) {
  Error err;
  const uint32_t V = h.vertex_count, T3 = 3 * h.target_count, N = h.basis_size;
  const uint8_t* sec[kSectionCount];
  const uint8_t* cursor = data + h.header_bytes;
  for (int i = 0; i < kSectionCount; ++i) {
    sec[i] = cursor;
    cursor += h.section_size[i];
  }
  dmc_decode_timing timing = {};
  Clock clock(p->timing != nullptr);
  const bool v2 = h.major >= 2;
  if (!(v2 ? decode_average2 : decode_average)(sec[kAverage], h.section_size[kAverage], T3, s, err))
    return finish(p, err);
  if (N > 0 && !decode_basis(sec[kBasis], h.section_size[kBasis], T3, N, v2, s, err)) return finish(p, err);
  clock.lap(&timing.basis_ns);
  if (N > 0) {
    Adjacency adj;
    if (!build_adjacency(p->indices, h.triangle_count, V, s.adjacency, &adj)) {
      err.set(DMC_ERR_INVALID_ARGUMENT, "triangle index out of range");
      return finish(p, err);
    }
    RangeDecoder flags, residuals;
    RansDecoder flags2, residuals2;
    if (v2) residuals2.init(sec[kResiduals], h.section_size[kResiduals]);
    else residuals.init(sec[kResiduals], h.section_size[kResiduals]);
    if (h.strategy != kS0) {
      if (v2) flags2.init(sec[kFlags], h.section_size[kFlags]);
      else flags.init(sec[kFlags], h.section_size[kFlags]);
    }
    TraversalRecorder recorder(h, s, p->base_positions, &flags, &flags2);
    Traversal<TraversalRecorder> walk(adj, s.traversal);
    walk.run(recorder);
    if (h.strategy != kS0 && !(v2 ? flags2.exhausted_exactly() : flags.exhausted_exactly())) {
      err.set(DMC_ERR_CORRUPT, "flag section length does not match its data");
      return finish(p, err);
    }
    clock.lap(&timing.traversal_ns);
    if (!(v2 ? decode_residuals2(h, s, recorder.count(), residuals2, err)
             : decode_residuals(h, s, recorder.count(), residuals, err)))
      return finish(p, err);
    if (!(v2 ? residuals2.exhausted_exactly() : residuals.exhausted_exactly())) {
      err.set(DMC_ERR_CORRUPT, "residual section length does not match its data");
      return finish(p, err);
    }
    clock.lap(&timing.entropy_ns);
    if (!predict_features(h, s, recorder.count(), err)) return finish(p, err);
    if (!factors) pack_features(V, N, s.features, s.packed);
    clock.lap(&timing.prediction_ns);
  }
  if (factors) copy_factors(h, s, factors);
  else reconstruct_targets(V, h.target_count, N, s.packed, s.basis, s.average, p->targets);
  clock.lap(&timing.reconstruction_ns);
  if (p->timing) *p->timing = timing;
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

}  // extern "C"

namespace dmc {
namespace {

bool factors_fit(const StreamHeader& h, const dmc_features* f) {
  const uint64_t V = h.vertex_count, T3 = 3 * uint64_t(h.target_count), N = h.basis_size;
  auto fits = [](const float* p, uint64_t have, uint64_t need) { return need == 0 || (p && have >= need); };
  return fits(f->features, f->feature_floats, V * N) && fits(f->basis, f->basis_floats, T3 * N) &&
         fits(f->average, f->average_floats, T3);
}

dmc_result decode_stream(const void* data, size_t size, dmc_decode_params* p, dmc_features* factors) {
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
  if (factors ? !factors_fit(h, factors) : (!p->targets || p->target_floats < out_floats)) {
    p->error_detail = factors ? "feature, basis or average buffer missing or too small"
                              : "target buffer missing or too small";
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
  dmc_result result = decode_with_scratch(bytes, h, s, p, factors);
  arena.release();
  if (owned) std::free(block);
  return result;
}

}  // namespace
}  // namespace dmc

extern "C" {

dmc_result dmc_decode(const void* data, size_t size, dmc_decode_params* p) {
  return decode_stream(data, size, p, nullptr);
}

dmc_result dmc_decode_features(const void* data, size_t size, dmc_decode_params* p, dmc_features* out) {
  if (!out) {
    if (p) p->error_detail = "null feature output";
    return DMC_ERR_INVALID_ARGUMENT;
  }
  return decode_stream(data, size, p, out);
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
