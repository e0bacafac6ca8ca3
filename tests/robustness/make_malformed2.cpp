// Writes tests/malformed/v2.0/: streams of bitstream 2.0 that break one
// rejection rule of spec/bitstream.md section 12 each, as the rule applies
// to 2.x (the 2.x-only rules of the rANS layer, component groups, section
// sizes and header fields, and every 1.x rule that still holds), controls
// that sit exactly on a limit and must pass, the mesh they are decoded
// against, and manifest.json (the schema of tests/malformed/manifest.json)
// with the dmc_result each must give. Run once; the files are then frozen,
// as the 1.0 corpus in tests/malformed/ is:
//
//   cmake --build build --target dmc_make_malformed2
//   build/tests/fuzz/dmc_make_malformed2 tests/malformed/v2.0
//
// Streams are built with the library's own writers (encode_morph and
// write_stream for the valid streams, RansEncoder, put_token_int and the
// residual contexts of residual_coder.h for the others; write_header and
// seal_stream), so every byte except the broken one is what a correct
// encoder writes. Where a broken stream needs its own writer (a group
// count, an exponent field), that writer is first checked to reproduce the
// library's bytes for the valid streams.
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/byte_io.h"
#include "common/format.h"
#include "common/int_coder.h"
#include "common/mesh_adjacency.h"
#include "common/prediction.h"
#include "common/rans_coder.h"
#include "common/residual_coder.h"
#include "common/stream_header.h"
#include "common/temporal_coder.h"
#include "common/token_coder.h"
#include "common/traversal.h"
#include "dmc/dmc_decode.h"
#include "dmc/dmc_encode.h"
#include "encode/basis_coder.h"
#include "encode/stream_writer.h"

using namespace dmc;
using Json = nlohmann::json;

namespace {

std::string out_dir;
Json cases = Json::array();

[[noreturn]] void die(const char* fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  std::vfprintf(stderr, fmt, ap);
  va_end(ap);
  std::fputc('\n', stderr);
  std::exit(1);
}

void write_file(const std::string& name, const std::vector<uint8_t>& bytes) {
  std::string path = out_dir + "/" + name;
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) {
    std::perror(path.c_str());
    std::exit(1);
  }
  if (!bytes.empty()) std::fwrite(bytes.data(), 1, bytes.size(), f);
  std::fclose(f);
}

// One case: the stream, the error it must give, the rule of section 12 it
// breaks, and how the test calls the decoder.
void add(const std::string& name, const std::vector<uint8_t>& s, const char* expect, const std::string& rule,
         Json call = Json::object()) {
  for (const Json& c : cases)
    if (c["file"] == name + ".dmc") die("duplicate case %s", name.c_str());
  write_file(name + ".dmc", s);
  Json c = {{"file", name + ".dmc"}, {"expect", expect}, {"rule", rule}};
  for (auto it = call.begin(); it != call.end(); ++it) c[it.key()] = *it;
  cases.push_back(c);
}

const char* result_name(dmc_result r) {
  switch (r) {
    case DMC_OK: return "DMC_OK";
    case DMC_ERR_INVALID_ARGUMENT: return "DMC_ERR_INVALID_ARGUMENT";
    case DMC_ERR_TRUNCATED: return "DMC_ERR_TRUNCATED";
    case DMC_ERR_BAD_MAGIC: return "DMC_ERR_BAD_MAGIC";
    case DMC_ERR_UNSUPPORTED_VERSION: return "DMC_ERR_UNSUPPORTED_VERSION";
    case DMC_ERR_CORRUPT: return "DMC_ERR_CORRUPT";
    case DMC_ERR_LIMIT: return "DMC_ERR_LIMIT";
    case DMC_ERR_OUT_OF_MEMORY: return "DMC_ERR_OUT_OF_MEMORY";
    case DMC_ERR_CONNECTIVITY_MISMATCH: return "DMC_ERR_CONNECTIVITY_MISMATCH";
    case DMC_ERR_BUFFER_TOO_SMALL: return "DMC_ERR_BUFFER_TOO_SMALL";
    case DMC_ERR_TRAILING_DATA: return "DMC_ERR_TRAILING_DATA";
    case DMC_ERR_BASE_MISMATCH: return "DMC_ERR_BASE_MISMATCH";
  }
  return "?";
}

// The context mesh: a 4 x 4 vertex grid, 18 triangles, 4 targets of a wave
// (the mesh of the 1.0 corpus).
struct Context {
  MorphPrimitive mesh;
  Context() {
    const int n = 3;
    for (int y = 0; y <= n; ++y)
      for (int x = 0; x <= n; ++x) mesh.base.insert(mesh.base.end(), {0.25f * x, 0.05f * float((x * y) % 3), 0.25f * y});
    mesh.vertex_count = (n + 1) * (n + 1);
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) {
        uint32_t a = uint32_t(y * (n + 1) + x), b = a + 1, c = a + n + 1, d = c + 1;
        mesh.indices.insert(mesh.indices.end(), {a, c, b, b, c, d});
      }
    const uint32_t T = 4, V = mesh.vertex_count;
    mesh.targets.resize(size_t(T) * V * 3);
    for (uint32_t t = 0; t < T; ++t)
      for (uint32_t v = 0; v < V; ++v)
        for (int a = 0; a < 3; ++a)
          mesh.targets[(size_t(t) * V + v) * 3 + a] =
              0.1f * std::sin(1.3f * float(t + 1) + 3.0f * mesh.base[3 * v + (a + 2) % 3] + float(a));
  }
  std::vector<uint8_t> file() const {
    std::vector<uint8_t> b = {'D', 'M', 'C', 'X'};
    put_u32(b, mesh.vertex_count);
    put_u32(b, uint32_t(mesh.indices.size()));
    for (uint32_t i : mesh.indices) put_u32(b, i);
    for (float f : mesh.base) put_f32(b, f);
    return b;
  }
};

std::vector<uint8_t> encode(const MorphPrimitive& m, uint8_t strategy, uint8_t predictor) {
  EncodeOptions o;
  o.mode = RateMode::kFixed;
  o.quant_bits = 5;
  o.basis_size = 3;
  o.strategy = strategy;
  o.predictor = predictor;
  o.threads = 1;
  std::vector<uint8_t> s;
  Status st = encode_morph(m, o, &s, nullptr);
  if (!st.ok) die("encode: %s", st.message.c_str());
  if (s[4] != kMajor || s[5] != kMinor) die("the encoder writes %u.%u, not 2.0", s[4], s[5]);
  return s;
}

// A stream split into its header and sections, and put back together (with
// the section sizes of the sections it holds, and a fresh CRC).
struct Parts {
  StreamHeader h;
  std::vector<uint8_t> sec[kSectionCount];
};

Parts split(const std::vector<uint8_t>& s) {
  Parts p;
  dmc_limits lim;
  dmc_default_limits(&lim);
  ParseResult r = parse_header(s.data(), s.size(), lim, &p.h);
  if (r.code != DMC_OK) die("split: %s", r.detail);
  size_t at = p.h.header_bytes;
  for (int i = 0; i < kSectionCount; ++i) {
    p.sec[i].assign(s.begin() + long(at), s.begin() + long(at + p.h.section_size[i]));
    at += p.h.section_size[i];
  }
  return p;
}

std::vector<uint8_t> join(Parts p, bool seal = true) {
  for (int i = 0; i < kSectionCount; ++i) p.h.section_size[i] = uint32_t(p.sec[i].size());
  std::vector<uint8_t> s;
  write_header(p.h, s);
  for (const auto& sec : p.sec) s.insert(s.end(), sec.begin(), sec.end());
  if (seal) seal_stream(s);
  return s;
}

// A 2.0 header with the given counts and section sizes, then |present|
// bytes of zeros (the sizes' sum by default).
std::vector<uint8_t> synthetic(uint32_t V, uint32_t M, uint32_t T, uint32_t N, uint8_t strategy,
                               std::vector<uint32_t> sizes, uint64_t present = UINT64_MAX) {
  StreamHeader h;
  h.major = kMajor;
  h.minor = kMinor;
  h.strategy = strategy;
  h.cost = 1;
  h.predictor = 0;
  h.vertex_count = V;
  h.triangle_count = M;
  h.target_count = T;
  h.basis_size = N;
  uint64_t total = 0;
  for (int i = 0; i < kSectionCount; ++i) {
    h.section_size[i] = sizes[size_t(i)];
    total += sizes[size_t(i)];
  }
  std::vector<uint8_t> s;
  write_header(h, s);
  if (present != UINT64_MAX) total = present;
  s.resize(s.size() + total, 0);
  seal_stream(s);
  return s;
}

std::vector<uint8_t> patched(std::vector<uint8_t> s, size_t at, uint8_t value, bool seal = true) {
  s[at] = value;
  if (seal) seal_stream(s);
  return s;
}

// ---------------------------------------------------------------------------
// The 2.x entropy layer, written with the library's coder.

// A value of magnitude in [2^26, 2^27) written as put_token_int writes it
// (the nonzero flag, token 15, the exponent field e - 15 = 11 in 4 raw
// bits, sign, first mantissa bit, 25 raw bits) but claiming exponent
// |exponent|: 26 is the valid one; 27 and above (fields 12 to 15) are above
// the largest, the rest then being what a decoder that clamps the exponent
// to 26 reads (spec 4.7 rejects the stream at the exponent; this decoder
// reads on and rejects it after the section), so the decoder stays in step
// and the exponent field is the only defect.
void put_escaped(RansEncoder& enc, SymbolModel& m, BitModel& sign, int32_t value, int exponent) {
  const uint32_t mag = magnitude(value);
  if (bit_length(mag) - 1 != kMaxExponent) die("put_escaped: %d is not of exponent 26", value);
  enc.put_bit(m.nonzero, 1);
  enc.put_symbol(m, kEscapeToken);
  enc.put_raw(uint32_t(exponent - kEscapeExponent), 4);
  enc.put_bit(sign, value < 0);
  const uint32_t rest = mag - (1u << kMaxExponent);
  enc.put_bit(m.top[kEscapeToken], int((rest >> (kMaxExponent - 1)) & 1));
  put_wide_raw(enc, rest & ((1u << (kMaxExponent - 1)) - 1), kMaxExponent - 1);
}

// What breaks a body: the exponent field of one value's token, and one raw
// bit after the last symbol the decoder reads (the encoder then starts from
// 2^17 + 1 instead of 2^16, so a decoder that reads the body exactly ends
// there: its final state is not 2^16, and no word is added).
struct Tamper {
  int64_t escape_at = -1;  // index of the value (temporal), or vertex (residuals)
  uint32_t escape_component = 0;
  int escape_field = 26;  // the exponent the escape claims
  bool extra_op = false;
};

void finish_body(RansEncoder& enc, const Tamper& t, std::vector<uint8_t>* out) {
  if (t.extra_op) enc.put_raw(1, 1);
  enc.finish(out);
}

// encode_temporal2 of temporal_coder.h, with the tamper's exponent field.
void put_temporal(RansEncoder& enc, TemporalModels2& models, const std::vector<int32_t>& v, int order,
                  const Tamper& t) {
  TemporalState st;
  for (uint32_t i = 0; i < v.size(); ++i) {
    const int64_t r = int64_t(v[i]) - temporal_prediction(v.data(), i, order);
    if (r > kMaxCodedMagnitude * 4 || r < -kMaxCodedMagnitude * 4) die("temporal residual too large");
    const int c = st.context(models, i);
    if (int64_t(i) == t.escape_at) put_escaped(enc, models.bucket[c], models.sign[c], int32_t(r), t.escape_field);
    else put_token_int(enc, models.bucket[c], models.sign[c], int32_t(r));
    st.update(models, i, int32_t(r));
  }
}

// The average section (spec section 5): step, order, the 3T values.
std::vector<uint8_t> average_section(float step, uint8_t order, const std::vector<int32_t>& values,
                                     const Tamper& t = Tamper()) {
  std::vector<uint8_t> sec;
  put_f32(sec, step);
  put_u8(sec, order);
  RansEncoder enc;
  TemporalModels2 models;
  put_temporal(enc, models, values, order, t);
  finish_body(enc, t, &sec);
  return sec;
}

// The basis section (spec section 6): N steps and orders, then N temporal
// sequences sharing one context; the tamper's escape is in the last one.
std::vector<uint8_t> basis_section(const std::vector<float>& steps, const std::vector<uint8_t>& orders,
                                   const std::vector<std::vector<int32_t>>& values, const Tamper& t = Tamper()) {
  std::vector<uint8_t> sec;
  for (size_t j = 0; j < steps.size(); ++j) {
    put_f32(sec, steps[j]);
    put_u8(sec, orders[j]);
  }
  RansEncoder enc;
  TemporalModels2 models;
  for (size_t j = 0; j < values.size(); ++j) {
    Tamper tj = t;
    if (j + 1 != values.size()) tj.escape_at = -1;
    put_temporal(enc, models, values[j], orders[j], tj);
  }
  finish_body(enc, t, &sec);
  return sec;
}

// The traversal of a mesh (spec section 8) as the decoder makes it: the
// vertices in the order they are reached, each a gate (v from a, b, c) or
// gate-less (n known vertices a, b), and the flags of strategies 1..3 read
// from a flag body (none for strategy 0: every flag is 1).
struct Event {
  bool gate;
  uint32_t v, a, b, c;
  int n;
};
struct Walk {
  std::vector<Event> events;
  std::vector<std::pair<int, int>> flags;  // (context, bit), in reading order
};

class Recorder {
 public:
  Recorder(uint32_t V, RansDecoder* flags) : flags_(flags), offers_(V, 0) {}
  void seed(uint32_t v, const uint32_t* known, int n) {
    walk.events.push_back({false, v, n > 0 ? known[0] : 0, n > 1 ? known[1] : 0, 0, n});
  }
  bool flag(const Gate& g) {
    if (!flags_) return true;
    uint8_t& offers = offers_[g.v4];
    const int k = offers < 2 ? offers : 2;
    const int bit = flags_->bit(models_[k]);
    walk.flags.push_back({k, bit});
    if (!bit && offers < 255) ++offers;
    return bit != 0;
  }
  void predict(const Gate& g) { walk.events.push_back({true, g.v4, g.v1, g.v2, g.v3, 3}); }
  bool failed() const { return false; }
  Walk walk;

 private:
  RansDecoder* flags_;
  std::vector<uint8_t> offers_;
  BitModel models_[3];
};

Walk walk_mesh(uint32_t V, const std::vector<uint32_t>& indices, const std::vector<uint8_t>* flag_body) {
  const uint32_t M = uint32_t(indices.size() / 3);
  std::vector<uint32_t> tris(3 * size_t(M)), pos(3 * size_t(M)), offsets(V + 1);
  std::vector<uint64_t> sorted(3 * size_t(M));
  AdjacencyStorage ast{tris.data(), sorted.data(), pos.data(), offsets.data()};
  Adjacency adj;
  if (!build_adjacency(indices.data(), M, V, ast, &adj)) die("walk: bad indices");
  const uint64_t gates = 6 * uint64_t(M);
  std::vector<uint8_t> tri_done(M), known(V);
  std::vector<uint32_t> queue(gates + 1), wait_head(V), wait_gate(gates), wait_next(gates);
  TraversalStorage tst{tri_done.data(), known.data(), queue.data(), wait_head.data(), wait_gate.data(),
                       wait_next.data()};
  RansDecoder dec;
  if (flag_body) dec.init(flag_body->data(), flag_body->size());
  Recorder rec(V, flag_body ? &dec : nullptr);
  Traversal<Recorder> walk(adj, tst);
  walk.run(rec);
  if (flag_body && !dec.exhausted_exactly()) die("walk: the flag body is not read exactly");
  return rec.walk;
}

// The 2.x flag section body (spec section 9) of the flags a walk read.
std::vector<uint8_t> flag_body(const Walk& w, const Tamper& t = Tamper()) {
  RansEncoder enc;
  BitModel models[3];
  for (const auto& f : w.flags) enc.put_bit(models[f.first], f.second);
  std::vector<uint8_t> out;
  finish_body(enc, t, &out);
  return out;
}

// The 2.x residual section body (spec section 10.4) of features |C| (V x N)
// along a walk, as write_stream's writer codes them: a gate vertex codes
// the groups of 8 components up to its last nonzero residual. Gate-less
// vertices without a known vertex name refs[v] (-1: none) and code
// coded[v * N + j] when |coded| is given, else their feature minus the
// prediction. The tamper may also replace one gate vertex's group count.
struct ResidualPlan {
  uint32_t V = 0, N = 0;
  bool geometric = false;
  const float* base = nullptr;
  const std::vector<int32_t>* features = nullptr;
  std::vector<int64_t> refs;
  const std::vector<int32_t>* coded = nullptr;
  uint32_t groups_vertex = UINT32_MAX;
  int64_t groups = 0;
  Tamper tamper;
};

std::vector<uint8_t> residual_body(const Walk& w, const ResidualPlan& p) {
  const uint32_t V = p.V, N = p.N;
  const int ref_bits = reference_bits(V);
  RansEncoder enc;
  ResidualModels2 m;
  std::vector<SymbolModel> seed(N);
  std::vector<BitModel> seed_sign(N);
  std::vector<uint32_t> mean(N, 16), groups_of(V, 0);
  std::vector<int32_t> stored(size_t(V) * N, 0), r(N);
  const int32_t* C = p.features ? p.features->data() : nullptr;
  auto row = [&](uint32_t v) { return C + size_t(v < V ? v : 0) * N; };
  auto codable = [](int64_t x) {
    if (x >= (int64_t(1) << 27) || x <= -(int64_t(1) << 27)) die("residual_body: a value beyond 2^27");
    return int32_t(x);
  };
  for (const Event& e : w.events) {
    if (!e.gate) {
      const int32_t* rows[2] = {C ? row(e.a) : nullptr, C ? row(e.b) : nullptr};
      int n = e.n;
      if (n == 0) {
        const int64_t ref = p.refs.empty() ? -1 : p.refs[e.v];
        enc.put_bit(m.reference, ref >= 0);
        if (ref >= 0) {
          const uint32_t x = uint32_t(ref);
          if (ref_bits > 16) enc.put_raw(x >> 16, ref_bits - 16);
          enc.put_raw(x & 0xFFFF, ref_bits > 16 ? 16 : ref_bits);
          rows[0] = C ? row(x) : nullptr;
          n = 1;
        }
      }
      for (uint32_t j = 0; j < N; ++j) {
        const int64_t value = p.coded ? (*p.coded)[size_t(e.v) * N + j] : row(e.v)[j] - seed_prediction(rows, n, j);
        put_token_int(enc, seed[j], seed_sign[j], codable(value));
      }
      groups_of[e.v] = 0;
      continue;
    }
    GateWeights gw;
    if (p.geometric)
      gw = geometric_weights(p.base + 3 * size_t(e.a), p.base + 3 * size_t(e.b), p.base + 3 * size_t(e.c),
                             p.base + 3 * size_t(e.v));
    for (uint32_t j = 0; j < N; ++j) r[j] = codable(row(e.v)[j] - gate_prediction(row(e.a), row(e.b), row(e.c), j, gw));
    uint32_t last = N;
    while (last > 0 && r[last - 1] == 0) --last;
    int64_t groups = (last + kCountGroup - 1) / kCountGroup;
    if (e.v == p.groups_vertex) groups = p.groups;
    const uint32_t predicted = count_prediction(groups_of[e.a], groups_of[e.b], groups_of[e.c]);
    const int cc = count_class(predicted);
    put_token_int(enc, m.count[cc], m.count_sign[cc], codable(groups - int64_t(predicted)));
    groups_of[e.v] = groups < 0 ? 0 : uint32_t(groups);
    const uint32_t L = groups <= 0 ? 0 : coded_components(uint32_t(groups), N);
    const int32_t *r1 = &stored[size_t(e.a) * N], *r2 = &stored[size_t(e.b) * N], *r3 = &stored[size_t(e.c) * N];
    uint64_t scaled = 0;
    for (uint32_t j = 0; j < L; ++j) {
      const int g = component_group(j);
      SymbolModel& sm = m.magnitude[g][magnitude_bucket(expected_magnitude(mean[j], r1[j], r2[j], r3[j], scaled))];
      BitModel& sb = m.sign[g][sign_context(r1[j], r2[j], r3[j])];
      if (int64_t(e.v) == p.tamper.escape_at && j == p.tamper.escape_component)
        put_escaped(enc, sm, sb, r[j], p.tamper.escape_field);
      else
        put_token_int(enc, sm, sb, r[j]);
      stored[size_t(e.v) * N + j] = r[j];
      scaled = r[j] == 0 ? 0 : rescaled(magnitude(r[j]), mean[j + 1 < L ? j + 1 : j], mean[j]);
      mean[j] = update_mean(mean[j], r[j]);
    }
  }
  std::vector<uint8_t> out;
  finish_body(enc, p.tamper, &out);
  return out;
}

// Features, basis and average of a stream, as the decoder gives them.
std::vector<int32_t> decoded_features(const std::vector<uint8_t>& s, const Context& ctx) {
  dmc_info info;
  if (dmc_read_info(s.data(), s.size(), nullptr, &info, nullptr) != DMC_OK) die("decoded_features: header");
  std::vector<float> f(size_t(info.vertex_count) * info.basis_size),
      b(3 * size_t(info.target_count) * info.basis_size), a(3 * size_t(info.target_count));
  dmc_features out = {f.data(), f.size(), b.data(), b.size(), a.data(), a.size()};
  dmc_decode_params p = {};
  p.indices = ctx.mesh.indices.data();
  p.index_count = ctx.mesh.indices.size();
  p.base_positions = ctx.mesh.base.data();
  if (dmc_decode_features(s.data(), s.size(), &p, &out) != DMC_OK) die("decoded_features: %s", p.error_detail);
  return std::vector<int32_t>(f.begin(), f.end());
}

// dmc_decode's result for |s| as the test calls it (the context mesh unless
// the call says otherwise).
dmc_result run(const std::vector<uint8_t>& s, const Json& c, const Context& ctx) {
  dmc_limits lim;
  dmc_default_limits(&lim);
  if (c.contains("limits"))
    for (auto it = c["limits"].begin(); it != c["limits"].end(); ++it) {
      if (it.key() == "max_vertices") lim.max_vertices = it->get<uint32_t>();
      else if (it.key() == "max_triangles") lim.max_triangles = it->get<uint32_t>();
      else if (it.key() == "max_targets") lim.max_targets = it->get<uint32_t>();
      else if (it.key() == "max_basis_size") lim.max_basis_size = it->get<uint32_t>();
      else if (it.key() == "max_output_bytes") lim.max_output_bytes = it->get<uint64_t>();
      else if (it.key() == "max_work_per_byte") lim.max_work_per_byte = it->get<uint64_t>();
      else die("unknown limit %s", it.key().c_str());
    }
  dmc_info info;
  const dmc_result ri = dmc_read_info(s.empty() ? nullptr : s.data(), s.size(), &lim, &info, nullptr);
  if (ri != DMC_OK || c.value("info_only", false)) return ri;
  const bool mesh = c.value("mesh", true);
  std::vector<float> out(info.output_floats + 1);
  dmc_decode_params p = {};
  p.indices = mesh && c.value("indices", true) ? ctx.mesh.indices.data() : nullptr;
  p.index_count = p.indices ? ctx.mesh.indices.size() : 0;
  p.base_positions = mesh && c.value("base", true) ? ctx.mesh.base.data() : nullptr;
  p.targets = out.data();
  p.target_floats = info.output_floats - (c.value("targets", "") == "short" ? 1 : 0);
  p.limits = &lim;
  return dmc_decode(s.data(), s.size(), &p);
}

// A broken stream's unbroken twin must decode: the broken part is then the
// only reason for the error.
void must_decode(const std::vector<uint8_t>& s, const std::string& what, const Context& ctx,
                 const Json& call = Json::object()) {
  const dmc_result r = run(s, call, ctx);
  if (r != DMC_OK) die("twin of %s does not decode: %s", what.c_str(), result_name(r));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s OUTDIR\n", argv[0]);
    return 2;
  }
  out_dir = argv[1];
  Context ctx;
  write_file("context.bin", ctx.file());
  const std::vector<uint8_t> valid = encode(ctx.mesh, kS2, kPredGeometric);
  const std::vector<uint8_t> valid_s0 = encode(ctx.mesh, kS0, kPredParallelogram);
  const Parts vp = split(valid), v0 = split(valid_s0);
  const uint32_t V = ctx.mesh.vertex_count, T = 4, N = vp.h.basis_size;
  const int32_t kMax = int32_t(kMaxCodedMagnitude);
  const Json no_mesh = {{"mesh", false}};
  if (v0.h.basis_size != N || N < 2) die("unexpected basis sizes %u %u", N, v0.h.basis_size);

  // This generator's writers reproduce the library's bytes for the valid
  // streams: the S2 flags and residuals (geometric weights) and the S0
  // residuals, from the features the decoder gives.
  const Walk walk_s2 = walk_mesh(V, ctx.mesh.indices, &vp.sec[kFlags]);
  const Walk walk_s0 = walk_mesh(V, ctx.mesh.indices, nullptr);
  const std::vector<int32_t> feat_s2 = decoded_features(valid, ctx), feat_s0 = decoded_features(valid_s0, ctx);
  ResidualPlan plan_s2;
  plan_s2.V = V;
  plan_s2.N = N;
  plan_s2.geometric = true;
  plan_s2.base = ctx.mesh.base.data();
  plan_s2.features = &feat_s2;
  ResidualPlan plan_s0 = plan_s2;
  plan_s0.geometric = false;
  plan_s0.features = &feat_s0;
  if (flag_body(walk_s2) != vp.sec[kFlags]) die("flag writer differs from write_stream");
  if (residual_body(walk_s2, plan_s2) != vp.sec[kResiduals]) die("residual writer differs (S2, geometric)");
  if (residual_body(walk_s0, plan_s0) != v0.sec[kResiduals]) die("residual writer differs (S0)");
  {
    // put_escaped with the valid field is put_token_int.
    std::vector<int32_t> x = {-kMax, 0, 0, kMax, 0, 0, -kMax, 0, 0};
    std::vector<uint8_t> a, b;
    RansEncoder e1, e2;
    TemporalModels2 m1, m2;
    encode_temporal2(e1, m1, x.data(), uint32_t(x.size()), 2);
    Tamper t;
    t.escape_at = 6;
    put_temporal(e2, m2, x, 2, t);
    e1.finish(&a);
    e2.finish(&b);
    if (a != b) die("put_escaped of exponent 26 differs from put_token_int");
  }
  for (int s = 0; s < kSectionCount; ++s)
    std::printf("section %d: S2 %zu bytes, S0 %zu bytes\n", s, vp.sec[s].size(), v0.sec[s].size());

  // Controls: what the broken streams are made from decodes.
  add("valid-s2-geometric", valid, "DMC_OK", "control: the context stream (S2, geometric predictor)");
  add("valid-s0-parallelogram", valid_s0, "DMC_OK", "control: the context stream (S0, parallelogram)");
  {
    Parts p = v0;
    p.h.basis_size = 0;
    p.sec[kBasis].clear();
    p.sec[kFlags].clear();
    p.sec[kResiduals].clear();
    add("valid-no-basis-average-only", join(p), "DMC_OK", "control: N = 0, every vertex is the average");
    p.h.vertex_count = 3;
    p.h.triangle_count = 0;
    p.h.target_count = 1;
    p.sec[kAverage] = average_section(0.5f, 0, {0, 0, 0});
    if (p.sec[kAverage].size() != 9) die("the smallest average section is %zu bytes", p.sec[kAverage].size());
    add("valid-average-body-4-bytes", join(p), "DMC_OK",
        "control: section_size[0] = 9, a rANS body of just its state (N = 0, T = 1)", no_mesh);
  }

  // Header (section 3) and its checks, in the spec's order.
  add("short-3-bytes", std::vector<uint8_t>(valid.begin(), valid.begin() + 3), "DMC_ERR_TRUNCATED",
      "fewer than 4 bytes");
  add("short-23-bytes", std::vector<uint8_t>(valid.begin(), valid.begin() + 23), "DMC_ERR_TRUNCATED",
      "fewer than 24 bytes");
  add("short-empty", {}, "DMC_ERR_INVALID_ARGUMENT", "no stream at all (NULL, 0)");
  add("bad-magic", patched(valid, 3, 'G'), "DMC_ERR_BAD_MAGIC", "wrong magic");
  add("bad-magic-glb", patched(patched(patched(patched(valid, 0, 'g'), 1, 'l'), 2, 'T'), 3, 'F'),
      "DMC_ERR_BAD_MAGIC", "wrong magic (a GLB)");
  add("major-0", patched(valid, 4, 0), "DMC_ERR_UNSUPPORTED_VERSION", "major other than 1 or 2 (0)");
  add("major-3", patched(valid, 4, 3), "DMC_ERR_UNSUPPORTED_VERSION", "major other than 1 or 2 (3)");
  add("major-3-fields-unknown", patched(patched(valid, 4, 3), 9, 7), "DMC_ERR_UNSUPPORTED_VERSION",
      "major other than 1 or 2 (before the fields: predictor 7)");
  if (vp.sec[kAverage][5] == 0) die("the average body starts with a 0 byte");
  add("major-1", patched(valid, 4, 1), "DMC_ERR_CORRUPT",
      "a 2.0 stream relabelled major 1 is read by 1.x rules (a range-coded body whose first byte is not 0): corrupt");
  add("minor-1", patched(valid, 5, 1), "DMC_OK", "control: any minor of major 2 is accepted (1)");
  add("minor-9", patched(valid, 5, 9), "DMC_OK", "control: any minor of major 2 is accepted (9)");
  add("minor-255", patched(valid, 5, 255), "DMC_OK", "control: any minor of major 2 is accepted (255)");
  add("quant-bits-any", patched(patched(valid, 10, 0x34), 11, 0x92), "DMC_OK",
      "control: quant_bits_q8 is informational");
  {
    // 2.x: the four fields together; corrupt in a 2.0 stream, a later
    // minor's feature in a 2.1+ stream (section 13).
    struct Field {
      const char* name;
      size_t at;
      uint8_t value;
      const char* rule;
    } fields[] = {{"flags-1", 6, 1, "flags not 0"},          {"flags-128", 6, 0x80, "flags not 0"},
                  {"strategy-4", 7, 4, "strategy above 3"},    {"strategy-255", 7, 255, "strategy above 3"},
                  {"cost-2", 8, 2, "cost above 1"},            {"predictor-2", 9, 2, "predictor above 1"},
                  {"predictor-255", 9, 255, "predictor above 1"}};
    for (const Field& f : fields) {
      add(std::string(f.name) + "-minor-0", patched(valid, f.at, f.value), "DMC_ERR_CORRUPT",
          std::string("2.x header field, minor 0: ") + f.rule + " (damage)");
      add(std::string(f.name) + "-minor-1", patched(patched(valid, f.at, f.value), 5, 1),
          "DMC_ERR_UNSUPPORTED_VERSION", std::string("2.x header field, minor above 0: ") + f.rule +
                                             " (a later minor's feature)");
    }
    add("cost-2-minor-255", patched(patched(valid, 8, 2), 5, 255), "DMC_ERR_UNSUPPORTED_VERSION",
        "2.x header field, minor above 0: cost above 1 (minor 255)");
    add("fields-two-minor-0", patched(patched(valid, 7, 9), 9, 3), "DMC_ERR_CORRUPT",
        "2.x header field, minor 0: strategy above 3 and predictor above 1 together");
    add("fields-two-minor-2", patched(patched(patched(valid, 6, 2), 8, 5), 5, 2), "DMC_ERR_UNSUPPORTED_VERSION",
        "2.x header field, minor above 0: flags not 0 and cost above 1 together");
    std::vector<uint8_t> s = patched(patched(valid, 9, 2), 5, 1);
    s.resize(25);
    s[24] = 0x90;
    add("fields-before-varints-minor-1", s, "DMC_ERR_UNSUPPORTED_VERSION",
        "2.x header field, minor above 0, checked before the varints (cut short here)");
    s[5] = 0;
    add("fields-before-varints-minor-0", s, "DMC_ERR_CORRUPT",
        "2.x header field, minor 0, checked before the varints (cut short here)");
  }
  {
    std::vector<uint8_t> s(valid.begin(), valid.begin() + 24);
    s.push_back(0x90);  // V continues into nothing
    add("varint-cut", s, "DMC_ERR_TRUNCATED", "a varint cut short");
    s = std::vector<uint8_t>(valid.begin(), valid.begin() + long(vp.h.header_bytes) - 1);
    add("varint-cut-last-size", s, "DMC_ERR_TRUNCATED", "a varint cut short (the last section size)");
    auto with_v = [&](std::vector<uint8_t> v_bytes) {
      std::vector<uint8_t> t(valid.begin(), valid.begin() + 24);
      t.insert(t.end(), v_bytes.begin(), v_bytes.end());
      std::vector<uint8_t> rest;
      put_varint(rest, vp.h.triangle_count);
      put_varint(rest, vp.h.target_count);
      put_varint(rest, vp.h.basis_size);
      for (uint32_t sz : vp.h.section_size) put_varint(rest, sz);
      t.insert(t.end(), rest.begin(), rest.end());
      t.insert(t.end(), valid.begin() + long(vp.h.header_bytes), valid.end());
      seal_stream(t);
      return t;
    };
    add("varint-overlong", with_v({uint8_t(0x80 | V), 0x00}), "DMC_ERR_TRUNCATED",
        "a malformed varint (overlong: ends in a 0x00 byte)");
    add("varint-fifth-byte", with_v({0x90, 0x80, 0x80, 0x80, 0x10}), "DMC_ERR_TRUNCATED",
        "a malformed varint (fifth byte above 0x0F: 2^32 or more)");
    add("varint-six-bytes", with_v({0x90, 0x80, 0x80, 0x80, 0x80, 0x00}), "DMC_ERR_TRUNCATED",
        "a malformed varint (more than 5 bytes)");
    add("varint-overlong-five-bytes", with_v({uint8_t(0x80 | V), 0x80, 0x80, 0x80, 0x00}), "DMC_ERR_TRUNCATED",
        "a malformed varint (overlong five-byte form of a small value)");
  }

  // Caps (section 12, defaults), checked before the counts.
  add("cap-vertices", synthetic((1u << 24) + 1, 0, 1, 0, kS0, {10, 0, 0, 0}), "DMC_ERR_LIMIT", "V above 2^24",
      no_mesh);
  add("cap-vertices-at-limit", synthetic(1u << 24, 0, 1, 0, kS0, {9, 0, 0, 0}), "DMC_OK",
      "control: V = 2^24 passes the cap (dmc_read_info only: 200 MB of output)",
      {{"mesh", false}, {"info_only", true}});
  add("cap-triangles", synthetic(3, (1u << 26) + 1, 1, 1, kS0, {9, 9, 0, 4}), "DMC_ERR_LIMIT", "M above 2^26",
      no_mesh);
  add("cap-targets", synthetic(3, 1, 4097, 1, kS0, {9, 9, 0, 4}), "DMC_ERR_LIMIT", "T above 4096", no_mesh);
  add("cap-basis", synthetic(3, 1, 4000, 1025, kS0, {9, 9, 0, 4}), "DMC_ERR_LIMIT", "N above 1024", no_mesh);
  add("cap-output", synthetic(1u << 24, 0, 64, 0, kS0, {10, 0, 0, 0}), "DMC_ERR_LIMIT",
      "output bytes 12 V T above 2^32", no_mesh);
  add("cap-work", synthetic(1000, 0, 1000, 100, kS0, {10, 0, 0, 0}), "DMC_ERR_LIMIT",
      "3 V T N above 2^22 x stream length", no_mesh);
  add("cap-work-lowered", valid, "DMC_ERR_LIMIT", "3 V T N above the caller's lowered work cap",
      {{"limits", {{"max_work_per_byte", 1}}}});
  add("cap-vertices-lowered", valid, "DMC_ERR_LIMIT", "V above the caller's lowered cap",
      {{"limits", {{"max_vertices", V - 1}}}});
  add("cap-output-before-counts", synthetic(1u << 24, 0, 64, 200, kS0, {9, 1004, 0, 4}), "DMC_ERR_LIMIT",
      "output bytes 12 V T above 2^32, before the counts (N > 3T too)", no_mesh);
  add("cap-work-before-counts", synthetic(1u << 16, 0, 1, 4, kS0, {9, 24, 0, 4}), "DMC_ERR_LIMIT",
      "3 V T N above the caller's lowered work cap, before the counts (N > 3T too)",
      {{"mesh", false}, {"limits", {{"max_work_per_byte", 16}}}});
  add("cap-vertices-before-counts", synthetic((1u << 24) + 1, 0, 0, 0, kS0, {10, 0, 0, 0}), "DMC_ERR_LIMIT",
      "V above 2^24, before the counts (T = 0 too)", no_mesh);

  // Counts (section 3 rules).
  add("count-targets-0", synthetic(3, 0, 0, 0, kS0, {10, 0, 0, 0}), "DMC_ERR_CORRUPT", "T = 0", no_mesh);
  add("count-basis-above-3T", synthetic(3, 0, 1, 4, kS0, {9, 24, 0, 4}), "DMC_ERR_CORRUPT", "N > 3T", no_mesh);
  add("count-basis-without-vertices", synthetic(0, 0, 1, 1, kS0, {9, 9, 0, 4}), "DMC_ERR_CORRUPT",
      "N > 0 with V = 0", no_mesh);
  {
    // N = 65536 is corrupt before the sections are compared with the stream
    // (they claim far more bytes than it has); N = 65535 passes the count
    // and fails there.
    const Json raised = {{"mesh", false},
                         {"limits", {{"max_basis_size", 65536}, {"max_targets", 21846}, {"max_work_per_byte", 1ull << 40}}}};
    add("count-basis-above-65535", synthetic(1, 0, 21846, 65536, kS0, {9, 5 * 65536 + 4, 0, 4}, 0),
        "DMC_ERR_CORRUPT", "2.x: N > 65535 (caps raised)", raised);
    add("count-basis-65535", synthetic(1, 0, 21845, 65535, kS0, {9, 5 * 65535 + 4, 0, 4}, 0), "DMC_ERR_TRUNCATED",
        "control: 2.x: N = 65535 passes the count rule (caps raised; then the sections are longer than the stream)",
        raised);
  }

  // Sections against the stream length.
  add("sections-past-end", std::vector<uint8_t>(valid.begin(), valid.end() - 1), "DMC_ERR_TRUNCATED",
      "sections longer than the stream");
  add("sections-past-end-synthetic", synthetic(3, 0, 1, 0, kS0, {601, 0, 0, 0}, 100), "DMC_ERR_TRUNCATED",
      "sections longer than the stream", no_mesh);
  {
    std::vector<uint8_t> s = valid;
    s.push_back(0);
    seal_stream(s);
    add("trailing-byte", s, "DMC_ERR_TRAILING_DATA", "bytes after the last section");
    s = valid;
    s.insert(s.end(), valid.begin(), valid.end());
    seal_stream(s);
    add("trailing-second-stream", s, "DMC_ERR_TRAILING_DATA", "bytes after the last section (two streams)");
  }

  // CRC.
  add("crc-body", patched(valid, valid.size() - 2, uint8_t(valid[valid.size() - 2] ^ 0x10), false),
      "DMC_ERR_CORRUPT", "CRC mismatch (a body byte changed)");
  add("crc-field", patched(valid, kCrcOffset, uint8_t(valid[kCrcOffset] ^ 1), false), "DMC_ERR_CORRUPT",
      "CRC mismatch (the CRC field changed)");
  add("crc-hash-field", patched(valid, 12, uint8_t(valid[12] ^ 1), false), "DMC_ERR_CORRUPT",
      "CRC mismatch (the connectivity hash changed without it)");
  add("crc-minor-field", patched(valid, 5, 1, false), "DMC_ERR_CORRUPT",
      "CRC mismatch (the minor changed without it)");

  // Section size rules of 2.x (section 3), each with the case on the limit.
  {
    const uint64_t S = kMaxSymbolsPerByte;
    add("size-average-empty", synthetic(3, 0, 1, 0, kS0, {0, 0, 0, 0}), "DMC_ERR_CORRUPT",
        "2.x: section_size[0] < 9 (no average section)", no_mesh);
    add("size-average-under-5", synthetic(3, 0, 1, 0, kS0, {4, 0, 0, 0}), "DMC_ERR_CORRUPT",
        "2.x: section_size[0] < 9 (4: not even step and order)", no_mesh);
    add("size-average-body-2", synthetic(3, 0, 1, 0, kS0, {7, 0, 0, 0}), "DMC_ERR_CORRUPT",
        "2.x: section_size[0] < 9 (a rANS body shorter than 4 bytes)", no_mesh);
    add("size-average-body-odd", synthetic(3, 0, 1, 0, kS0, {10, 0, 0, 0}), "DMC_ERR_CORRUPT",
        "2.x: section_size[0] - 5 odd", no_mesh);
    {
      Parts p = vp;
      p.sec[kAverage].push_back(0);
      add("size-average-body-extra-byte", join(p), "DMC_ERR_CORRUPT",
          "2.x: section_size[0] - 5 odd (a valid body and one byte)");
    }
    const uint32_t t_avg = uint32_t(S * (9 - 5 + 8) / 3);  // 65536
    add("size-average-for-targets-at-limit", synthetic(1, 0, t_avg, 0, kS0, {9, 0, 0, 0}), "DMC_OK",
        "control: 2.x: 3T = 16384 (section_size[0] - 5 + 8) passes (dmc_read_info only)",
        {{"mesh", false}, {"info_only", true}, {"limits", {{"max_targets", t_avg + 1}}}});
    add("size-average-for-targets", synthetic(1, 0, t_avg + 1, 0, kS0, {9, 0, 0, 0}), "DMC_ERR_CORRUPT",
        "2.x: 3T > 16384 (section_size[0] - 5 + 8)", {{"mesh", false}, {"limits", {{"max_targets", t_avg + 1}}}});
    add("size-sections-without-basis", synthetic(3, 0, 1, 0, kS0, {9, 0, 0, 4}), "DMC_ERR_CORRUPT",
        "N = 0 but a basis, flag or residual section", no_mesh);
    add("size-basis-without-basis", synthetic(3, 0, 1, 0, kS0, {9, 9, 0, 0}), "DMC_ERR_CORRUPT",
        "N = 0 but a basis, flag or residual section (basis)", no_mesh);
    add("size-basis-under-5N", synthetic(3, 0, 1, 2, kS0, {9, 9, 0, 4}), "DMC_ERR_CORRUPT",
        "2.x: section_size[1] < 5N + 4 (below 5N)", no_mesh);
    add("size-basis-body-2", synthetic(3, 0, 1, 2, kS0, {9, 12, 0, 4}), "DMC_ERR_CORRUPT",
        "2.x: section_size[1] < 5N + 4 (a rANS body shorter than 4 bytes)", no_mesh);
    add("size-basis-body-odd", synthetic(3, 0, 1, 2, kS0, {9, 15, 0, 4}), "DMC_ERR_CORRUPT",
        "2.x: section_size[1] - 5N odd", no_mesh);
    const uint32_t t_basis = uint32_t(S * (4 + 8) / (3 * 2));  // 32768, N = 2
    const Json basis_limits = {{"max_targets", t_basis + 1}};
    add("size-basis-for-values-at-limit", synthetic(1, 0, t_basis, 2, kS0, {9, 14, 0, 4}), "DMC_OK",
        "control: 2.x: 3TN = 16384 (section_size[1] - 5N + 8) passes (dmc_read_info only)",
        {{"mesh", false}, {"info_only", true}, {"limits", basis_limits}});
    add("size-basis-for-values", synthetic(1, 0, t_basis + 1, 2, kS0, {9, 14, 0, 4}), "DMC_ERR_CORRUPT",
        "2.x: 3TN > 16384 (section_size[1] - 5N + 8)", {{"mesh", false}, {"limits", basis_limits}});
    add("size-residuals-empty", synthetic(3, 0, 1, 1, kS0, {9, 9, 0, 0}), "DMC_ERR_CORRUPT",
        "2.x: section_size[3] < 4 (no residual section)", no_mesh);
    add("size-residuals-body-2", synthetic(3, 0, 1, 1, kS0, {9, 9, 0, 2}), "DMC_ERR_CORRUPT",
        "2.x: section_size[3] < 4 (a rANS body shorter than 4 bytes)", no_mesh);
    add("size-residuals-body-odd", synthetic(3, 0, 1, 1, kS0, {9, 9, 0, 5}), "DMC_ERR_CORRUPT",
        "2.x: section_size[3] odd", no_mesh);
    const uint32_t v_res = uint32_t(S * (4 + 8));  // 196608
    add("size-residuals-for-vertices-at-limit", synthetic(v_res, 0, 1, 1, kS0, {9, 9, 0, 4}), "DMC_OK",
        "control: 2.x: V = 16384 (section_size[3] + 8) passes (dmc_read_info only)",
        {{"mesh", false}, {"info_only", true}});
    add("size-residuals-for-vertices", synthetic(v_res + 1, 0, 1, 1, kS0, {9, 9, 0, 4}), "DMC_ERR_CORRUPT",
        "2.x: V > 16384 (section_size[3] + 8)", no_mesh);
    add("size-residuals-for-vertices-not-values", synthetic(v_res, 0, 1, 3, kS0, {9, 19, 0, 4}), "DMC_OK",
        "control: 2.x bounds V, not V N, by the residual bytes (V N = 3 x 16384 (section_size[3] + 8); "
        "dmc_read_info only)",
        {{"mesh", false}, {"info_only", true}});
    add("size-flags-with-s0", synthetic(3, 0, 1, 1, kS0, {9, 9, 4, 4}), "DMC_ERR_CORRUPT",
        "strategy 0 with a flag section", no_mesh);
    add("size-no-flags-with-s2", synthetic(3, 0, 1, 1, kS2, {9, 9, 0, 4}), "DMC_ERR_CORRUPT",
        "strategy 1..3 without a flag section (2.x: section_size[2] < 4)", no_mesh);
    add("size-flags-body-2-with-s1", synthetic(3, 0, 1, 1, kS1, {9, 9, 2, 4}), "DMC_ERR_CORRUPT",
        "2.x: strategy 1..3 and section_size[2] < 4 (a rANS body shorter than 4 bytes)", no_mesh);
    add("size-flags-body-odd-with-s3", synthetic(3, 0, 1, 1, kS3, {9, 9, 5, 4}), "DMC_ERR_CORRUPT",
        "2.x: strategy 1..3 and section_size[2] odd", no_mesh);
  }

  // The caller's inputs (section 7).
  {
    Parts p = vp;
    p.h.triangle_count += 1;
    add("caller-index-count", join(p), "DMC_ERR_CONNECTIVITY_MISMATCH", "index count differs (3M)");
    p = vp;
    p.h.connectivity_hash ^= 0x100;
    add("caller-connectivity-hash", join(p), "DMC_ERR_CONNECTIVITY_MISMATCH", "connectivity hash differs");
    add("caller-indices-missing", valid, "DMC_ERR_CONNECTIVITY_MISMATCH", "no indices for a stream with triangles",
        {{"indices", false}});
    p = v0;
    p.h.vertex_count = V - 1;  // the grid's last vertex index is now out of range
    add("caller-index-out-of-range", join(p), "DMC_ERR_INVALID_ARGUMENT", "an index >= V");
    add("caller-base-missing", valid, "DMC_ERR_INVALID_ARGUMENT", "base positions missing (predictor 1)",
        {{"base", false}});
    add("caller-base-not-needed", valid_s0, "DMC_OK", "control: predictor 0 needs no base positions",
        {{"base", false}});
    p = vp;
    p.h.base_hash ^= 1;
    add("caller-base-hash", join(p), "DMC_ERR_BASE_MISMATCH", "base hash mismatch (predictor 1)");
    add("caller-targets-short", valid, "DMC_ERR_BUFFER_TOO_SMALL", "output buffer one float short",
        {{"targets", "short"}});
    p = v0;
    p.h.basis_size = 0;
    p.sec[kBasis].clear();
    p.sec[kResiduals].clear();
    p.h.connectivity_hash ^= 1;
    add("caller-mesh-not-read-without-basis", join(p), "DMC_OK",
        "control: N = 0, the caller's indices are not checked (their hash differs)");
  }

  // Steps and orders (sections 5, 6).
  {
    auto with_average_step = [&](float step) {
      Parts p = vp;
      std::vector<uint8_t> b;
      put_f32(b, step);
      std::copy(b.begin(), b.end(), p.sec[kAverage].begin());
      return join(p);
    };
    add("average-step-nan", with_average_step(std::numeric_limits<float>::quiet_NaN()), "DMC_ERR_CORRUPT",
        "a step not finite (average, NaN)");
    add("average-step-inf", with_average_step(std::numeric_limits<float>::infinity()), "DMC_ERR_CORRUPT",
        "a step not finite (average, infinity)");
    add("average-step-zero", with_average_step(0.0f), "DMC_ERR_CORRUPT", "a step not in (0, 1e30) (average, 0)");
    add("average-step-negative-zero", with_average_step(-0.0f), "DMC_ERR_CORRUPT",
        "a step not in (0, 1e30) (average, -0)");
    add("average-step-negative", with_average_step(-0.5f), "DMC_ERR_CORRUPT", "a step not in (0, 1e30) (average)");
    add("average-step-1e30", with_average_step(1e30f), "DMC_ERR_CORRUPT", "a step not in (0, 1e30) (average, 1e30)");
    add("average-step-denormal", with_average_step(1e-45f), "DMC_OK", "control: a tiny positive step is valid");
    Parts p = vp;
    p.sec[kAverage][4] = 3;
    add("average-order-3", join(p), "DMC_ERR_CORRUPT", "an order above 2 (average)");
    auto with_basis_step = [&](uint32_t j, float step) {
      Parts q = vp;
      std::vector<uint8_t> b;
      put_f32(b, step);
      std::copy(b.begin(), b.end(), q.sec[kBasis].begin() + 5 * j);
      return join(q);
    };
    add("basis-step-nan", with_basis_step(0, std::numeric_limits<float>::quiet_NaN()), "DMC_ERR_CORRUPT",
        "a step not finite (basis 0)");
    add("basis-step-1e30", with_basis_step(N - 1, 1e30f), "DMC_ERR_CORRUPT", "a step not in (0, 1e30) (last basis)");
    add("basis-step-negative", with_basis_step(1, -1.0f), "DMC_ERR_CORRUPT", "a step not in (0, 1e30) (basis 1)");
    p = vp;
    p.sec[kBasis][5 * 1 + 4] = 7;
    add("basis-order-7", join(p), "DMC_ERR_CORRUPT", "an order above 2 (basis 1)");
  }

  // The basis of the remaining cases: the valid stream's steps, all values 1.
  std::vector<float> steps;
  for (uint32_t j = 0; j < N; ++j) {
    ByteReader r(vp.sec[kBasis].data() + 5 * j, 5);
    steps.push_back(r.f32());
  }
  const std::vector<uint8_t> ones_orders(N, 1);
  const std::vector<std::vector<int32_t>> ones(N, std::vector<int32_t>(3 * T, 1));

  // Decoded values outside [-2^24, 2^24] (sections 5, 6, 10), and on it.
  {
    std::vector<int32_t> avg(3 * T, 0);
    avg[5] = kMax;
    Parts p = vp;
    p.sec[kAverage] = average_section(0.001f, 0, avg);
    add("value-average-at-limit", join(p), "DMC_OK", "control: an average value of 2^24 is valid");
    avg[5] = kMax + 1;
    p.sec[kAverage] = average_section(0.001f, 0, avg);
    add("value-average", join(p), "DMC_ERR_CORRUPT", "a decoded value outside [-2^24, 2^24] (average)");
    avg.assign(3 * T, 0);
    avg[7] = -kMax;
    avg[10] = kMax;  // order 2 predicts 2 (2^24) - (-2^24): the residual brings it back
    p.sec[kAverage] = average_section(0.001f, 2, avg);
    add("value-average-order-2", join(p), "DMC_OK", "control: predictions may leave the range, values may not");
    std::vector<std::vector<int32_t>> b = ones;
    b[N - 1][3 * T - 1] = -kMax - 1;
    p = vp;
    p.sec[kBasis] = basis_section(steps, ones_orders, b);
    add("value-basis", join(p), "DMC_ERR_CORRUPT", "a decoded value outside [-2^24, 2^24] (last basis value)");
    b[N - 1][3 * T - 1] = -kMax;
    p.sec[kBasis] = basis_section(steps, ones_orders, b);
    add("value-basis-at-limit", join(p), "DMC_OK", "control: a basis value of -2^24 is valid");
  }

  // Isolated vertices (M = 0, strategy 0, T = 1): each vertex an optional
  // reference (refs[v] >= 0 names one) and N coded seed values (10.4).
  auto isolated = [&](uint32_t nv, uint32_t n, const std::vector<int64_t>& refs, const std::vector<int32_t>& coded,
                      uint8_t strategy = kS0, std::vector<uint8_t> flags = {}) {
    Parts p;
    p.h.major = kMajor;
    p.h.minor = kMinor;
    p.h.strategy = strategy;
    p.h.cost = 1;
    p.h.predictor = kPredParallelogram;
    p.h.vertex_count = nv;
    p.h.triangle_count = 0;
    p.h.target_count = 1;
    p.h.basis_size = n;
    p.h.connectivity_hash = dmc_connectivity_hash(nullptr, 0);
    p.sec[kAverage] = average_section(0.5f, 0, {1, 2, 3});
    p.sec[kBasis] = basis_section(std::vector<float>(n, 0.25f), std::vector<uint8_t>(n, 0),
                                  std::vector<std::vector<int32_t>>(n, {1, -1, 2}));
    ResidualPlan rp;
    rp.V = nv;
    rp.N = n;
    rp.refs = refs;
    rp.coded = &coded;
    p.sec[kResiduals] = residual_body(walk_mesh(nv, {}, nullptr), rp);
    p.sec[kFlags] = flags;
    return join(p);
  };
  {
    add("value-feature-seed", isolated(3, 1, {-1, -1, -1}, {5, kMax + 1, 0}), "DMC_ERR_CORRUPT",
        "a decoded value outside [-2^24, 2^24] (a seed feature)", no_mesh);
    add("value-feature-seed-at-limit", isolated(3, 1, {-1, -1, -1}, {5, -kMax, 0}), "DMC_OK",
        "control: isolated vertices with a feature of -2^24", no_mesh);
    add("value-feature-seed-reference", isolated(3, 1, {-1, 0, -1}, {kMax, 1, 0}), "DMC_ERR_CORRUPT",
        "a decoded value outside [-2^24, 2^24] (a seed predicted from its reference)", no_mesh);
    std::vector<int32_t> f(size_t(V) * N, 0);
    f[size_t(V - 1) * N + 1] = kMax + 1;  // the grid's last vertex is reached through a gate
    Parts p = v0;
    ResidualPlan rp = plan_s0;
    rp.features = &f;
    p.sec[kResiduals] = residual_body(walk_s0, rp);
    add("value-feature-gate", join(p), "DMC_ERR_CORRUPT",
        "a decoded value outside [-2^24, 2^24] (a gate-predicted feature)");
    f[size_t(V - 1) * N + 1] = kMax;
    p.sec[kResiduals] = residual_body(walk_s0, rp);
    add("value-feature-gate-at-limit", join(p), "DMC_OK", "control: a gate-predicted feature of 2^24");
  }

  // Reference vertices (sections 10.1, 10.4; in 2.x an index of more than
  // 16 bits is read high part first).
  add("reference-valid", isolated(3, 2, {-1, 0, 1}, {1, 2, 3, 4, 5, 6}), "DMC_OK",
      "control: references to decoded vertices", no_mesh);
  add("reference-not-below-V", isolated(3, 2, {-1, 3, -1}, {1, 2, 3, 4, 5, 6}), "DMC_ERR_CORRUPT",
      "a bad reference vertex (index >= V)", no_mesh);
  add("reference-not-decoded", isolated(3, 2, {-1, 2, -1}, {1, 2, 3, 4, 5, 6}), "DMC_ERR_CORRUPT",
      "a bad reference vertex (not decoded yet)", no_mesh);
  add("reference-itself", isolated(3, 2, {0, -1, -1}, {1, 2, 3, 4, 5, 6}), "DMC_ERR_CORRUPT",
      "a bad reference vertex (the vertex itself)", no_mesh);

  // Without triangles strategy 1 reads no flag: its body is the state 2^16
  // alone (what write_stream writes), on the initial-state limit.
  add("body-flags-empty-state-2-16", isolated(3, 1, {-1, -1, -1}, {1, 2, 3}, kS1, {0x00, 0x00, 0x01, 0x00}),
      "DMC_OK", "control: a flag body of the state 2^16 alone (M = 0, strategy 1: no flag read)", no_mesh);
  add("body-flags-empty-state-2-16-minus-1", isolated(3, 1, {-1, -1, -1}, {1, 2, 3}, kS1, {0xFF, 0xFF, 0x00, 0x00}),
      "DMC_ERR_CORRUPT", "2.x: a section body whose initial state is below 2^16 (flags: 2^16 - 1, no flag read)",
      no_mesh);
  add("body-flags-empty-state-2-16-plus-1", isolated(3, 1, {-1, -1, -1}, {1, 2, 3}, kS1, {0x01, 0x00, 0x01, 0x00}),
      "DMC_ERR_CORRUPT", "2.x: a section body whose final state is not 2^16 (flags: 2^16 + 1, no flag read)",
      no_mesh);
  add("body-flags-empty-extra-word", isolated(3, 1, {-1, -1, -1}, {1, 2, 3}, kS1, {0x00, 0x00, 0x01, 0x00, 0, 0}),
      "DMC_ERR_CORRUPT", "a section body not consumed exactly (flags: the state 2^16 and a word, no flag read)",
      no_mesh);
  {
    const uint32_t nv = 65538;  // reference_bits = 17
    std::vector<int64_t> refs(nv, -1);
    std::vector<int32_t> coded(nv, 0);
    coded[65536] = 5;
    refs[nv - 1] = 65536;  // high part 1, low part 0
    add("reference-17-bits", isolated(nv, 1, refs, coded), "DMC_OK",
        "control: a reference of 17 bits (V = 65538), high part first", no_mesh);
    refs[nv - 1] = 131071;
    add("reference-17-bits-not-below-V", isolated(nv, 1, refs, coded), "DMC_ERR_CORRUPT",
        "a bad reference vertex (a 17-bit index >= V)", no_mesh);
  }

  // Escaped exponents (4.7): 26 is the largest. Each value is exactly
  // -2^26 and lands in range only because its prediction is 3 x 2^24
  // (order 2 after -2^24, 2^24; a parallelogram over 2^24, 2^24, -2^24), so
  // the exponent field is the only thing wrong with the broken stream.
  {
    std::vector<int32_t> avg(3 * T, 0);
    avg[0] = -kMax;
    avg[3] = kMax;
    avg[6] = -kMax;
    Tamper t;
    t.escape_at = 6;
    Parts p = vp;
    p.sec[kAverage] = average_section(0.001f, 2, avg, t);
    add("escape-average-exponent-26", join(p), "DMC_OK", "control: an escaped exponent of 26 (average)");
    t.escape_field = 27;
    p.sec[kAverage] = average_section(0.001f, 2, avg, t);
    add("escape-average-exponent-27", join(p), "DMC_ERR_CORRUPT", "2.x: an escaped exponent above 26 (average, 27)");
    t.escape_field = 29;
    p.sec[kAverage] = average_section(0.001f, 2, avg, t);
    add("escape-average-exponent-29", join(p), "DMC_ERR_CORRUPT", "2.x: an escaped exponent above 26 (average, 29)");

    std::vector<std::vector<int32_t>> b = ones;
    std::vector<uint8_t> orders = ones_orders;
    orders[N - 1] = 2;
    b[N - 1] = avg;
    t.escape_field = 26;
    p = vp;
    p.sec[kBasis] = basis_section(steps, orders, b, t);
    add("escape-basis-exponent-26", join(p), "DMC_OK", "control: an escaped exponent of 26 (last basis vector)");
    t.escape_field = 27;
    p.sec[kBasis] = basis_section(steps, orders, b, t);
    add("escape-basis-exponent-27", join(p), "DMC_ERR_CORRUPT",
        "2.x: an escaped exponent above 26 (last basis vector, 27)");

    // The last gate of the S0 walk predicts v from a, b, c.
    const Event* last = nullptr;
    for (const Event& e : walk_s0.events)
      if (e.gate) last = &e;
    std::vector<int32_t> f(size_t(V) * N, 0);
    f[size_t(last->a) * N] = kMax;
    f[size_t(last->b) * N] = kMax;
    f[size_t(last->c) * N] = -kMax;
    f[size_t(last->v) * N] = -kMax;
    ResidualPlan rp = plan_s0;
    rp.features = &f;
    rp.tamper.escape_at = last->v;
    rp.tamper.escape_component = 0;
    p = v0;
    p.sec[kResiduals] = residual_body(walk_s0, rp);
    add("escape-residual-exponent-26", join(p), "DMC_OK", "control: an escaped exponent of 26 (a gate residual)");
    rp.tamper.escape_field = 27;
    p.sec[kResiduals] = residual_body(walk_s0, rp);
    add("escape-residual-exponent-27", join(p), "DMC_ERR_CORRUPT",
        "2.x: an escaped exponent above 26 (a gate residual, 27)");
  }

  // Component groups (10.4): a gate vertex's group count G must be within
  // 0 .. ceil(N / 8). N = 9: ceil is 2 (floor + 1 too), N = 8: ceil is 1.
  {
    const Event* last = nullptr;
    const Event* first = nullptr;
    for (const Event& e : walk_s0.events)
      if (e.gate) {
        last = &e;
        if (!first) first = &e;
      }
    for (uint32_t n : {8u, 9u}) {
      std::vector<int32_t> f(size_t(V) * n, 0);
      f[size_t(last->v) * n + (n - 1)] = 5;  // the last component of the last gate vertex
      Parts p = v0;
      p.h.basis_size = n;
      p.sec[kBasis] = basis_section(std::vector<float>(n, 0.01f), std::vector<uint8_t>(n, 1),
                                    std::vector<std::vector<int32_t>>(n, std::vector<int32_t>(3 * T, 1)));
      ResidualPlan rp = plan_s0;
      rp.N = n;
      rp.features = &f;
      p.sec[kResiduals] = residual_body(walk_s0, rp);
      const std::string sn = "-N" + std::to_string(n);
      const uint32_t ceil_groups = (n + 7) / 8;
      add("groups-max" + sn, join(p), "DMC_OK",
          "control: group counts 0 and ceil(N / 8) = " + std::to_string(ceil_groups) + " (N = " + std::to_string(n) +
              ")");
      rp.groups_vertex = last->v;
      rp.groups = ceil_groups + 1;
      p.sec[kResiduals] = residual_body(walk_s0, rp);
      add("groups-above-max" + sn, join(p), "DMC_ERR_CORRUPT",
          "2.x: a group count above ceil(N / 8) (" + std::to_string(ceil_groups + 1) + ", N = " + std::to_string(n) +
              ")");
      rp.groups_vertex = first->v;
      rp.groups = -1;
      p.sec[kResiduals] = residual_body(walk_s0, rp);
      add("groups-negative" + sn, join(p), "DMC_ERR_CORRUPT",
          "2.x: a group count below 0 (-1, N = " + std::to_string(n) + ")");
    }
    // On the context stream itself (N = 3): one group at most.
    ResidualPlan rp = plan_s0;
    rp.groups_vertex = last->v;
    rp.groups = 2;
    Parts p = v0;
    p.sec[kResiduals] = residual_body(walk_s0, rp);
    add("groups-above-max-N3", join(p), "DMC_ERR_CORRUPT", "2.x: a group count above ceil(N / 8) (2, N = 3)");
    // A group of zeros where the writer codes none: valid.
    const uint32_t n = 9;
    std::vector<int32_t> f(size_t(V) * n, 0);
    p = v0;
    p.h.basis_size = n;
    p.sec[kBasis] = basis_section(std::vector<float>(n, 0.01f), std::vector<uint8_t>(n, 1),
                                  std::vector<std::vector<int32_t>>(n, std::vector<int32_t>(3 * T, 1)));
    rp.N = n;
    rp.features = &f;
    rp.groups_vertex = first->v;
    rp.groups = 1;
    p.sec[kResiduals] = residual_body(walk_s0, rp);
    add("groups-one-of-zeros-N9", join(p), "DMC_OK",
        "control: a group count of 1 where every residual is zero (valid, though the writer codes 0)");
  }

  // rANS bodies (4.5) of each section: shorter than 4 bytes or of odd
  // length (section 3), an initial state below 2^16, a final state other
  // than 2^16, not read exactly (a word too many, or a word short: overrun).
  {
    struct Sec {
      int id;
      const char* name;
      size_t body;  // offset of the rANS body
    };
    const Sec secs[] = {{kAverage, "average", 5}, {kBasis, "basis", 5 * size_t(N)}, {kFlags, "flags", 0},
                        {kResiduals, "residuals", 0}};
    for (const Sec& s : secs) {
      const std::string n = s.name;
      Parts p = vp;
      if (p.sec[s.id].size() < s.body + 6) die("the %s body has no word to drop", s.name);
      p.sec[s.id].insert(p.sec[s.id].end(), {0, 0});
      add("body-" + n + "-extra-word", join(p), "DMC_ERR_CORRUPT",
          "a section body not consumed exactly (" + n + ": one word too many)");
      p = vp;
      p.sec[s.id].resize(p.sec[s.id].size() - 2);
      add("body-" + n + "-overrun", join(p), "DMC_ERR_CORRUPT",
          "a section body not consumed exactly (" + n + ": one word short, read past its end)");
      p = vp;
      p.sec[s.id].push_back(0);
      add("body-" + n + "-extra-byte", join(p), "DMC_ERR_CORRUPT",
          "2.x: a section size of odd length (" + n + ": a valid body and one byte)");
      p = vp;
      p.sec[s.id].resize(s.body + 2);
      add("body-" + n + "-2-bytes", join(p), "DMC_ERR_CORRUPT",
          "2.x: a rANS body shorter than 4 bytes (" + n + ": the first 2 bytes of the state)");
      p = vp;
      p.sec[s.id][s.body + 2] = 0;
      p.sec[s.id][s.body + 3] = 0;
      add("body-" + n + "-initial-state", join(p), "DMC_ERR_CORRUPT",
          "2.x: a section body whose initial state is below 2^16 (" + n + ": its upper 16 bits zeroed)");
    }
    // Final states: the same data and one raw bit more (Tamper::extra_op).
    Tamper t;
    t.extra_op = true;
    std::vector<int32_t> avg(3 * T, 0);
    avg[4] = 300;
    avg[9] = -77;
    Parts p = vp;
    p.sec[kAverage] = average_section(0.001f, 1, avg);
    must_decode(join(p), "body-average-final-state", ctx);
    p.sec[kAverage] = average_section(0.001f, 1, avg, t);
    add("body-average-final-state", join(p), "DMC_ERR_CORRUPT",
        "2.x: a section body whose final state is not 2^16 (average: 2^17 + 1)");
    p = vp;
    p.sec[kBasis] = basis_section(steps, ones_orders, ones);
    must_decode(join(p), "body-basis-final-state", ctx);
    p.sec[kBasis] = basis_section(steps, ones_orders, ones, t);
    add("body-basis-final-state", join(p), "DMC_ERR_CORRUPT",
        "2.x: a section body whose final state is not 2^16 (basis: 2^17 + 1)");
    p = vp;
    p.sec[kFlags] = flag_body(walk_s2, t);
    add("body-flags-final-state", join(p), "DMC_ERR_CORRUPT",
        "2.x: a section body whose final state is not 2^16 (flags: 2^17 + 1)");
    p = vp;
    ResidualPlan rp = plan_s2;
    rp.tamper = t;
    p.sec[kResiduals] = residual_body(walk_s2, rp);
    add("body-residuals-final-state", join(p), "DMC_ERR_CORRUPT",
        "2.x: a section body whose final state is not 2^16 (residuals: 2^17 + 1)");
    p = v0;
    rp = plan_s0;
    rp.tamper = t;
    p.sec[kResiduals] = residual_body(walk_s0, rp);
    add("body-residuals-final-state-s0", join(p), "DMC_ERR_CORRUPT",
        "2.x: a section body whose final state is not 2^16 (residuals, strategy 0)");
    p = v0;
    p.sec[kResiduals].insert(p.sec[kResiduals].end(), {0, 0});
    add("body-residuals-extra-word-s0", join(p), "DMC_ERR_CORRUPT",
        "a section body not consumed exactly (residuals, strategy 0)");
  }

  // Self-check against this decoder, and the stage each case fails in:
  // "header" when dmc_read_info refuses it too (with the same code).
  int bad = 0;
  for (Json& c : cases) {
    std::vector<uint8_t> s;
    {
      std::FILE* f = std::fopen((out_dir + "/" + c["file"].get<std::string>()).c_str(), "rb");
      int ch;
      while ((ch = std::fgetc(f)) != EOF) s.push_back(uint8_t(ch));
      std::fclose(f);
    }
    Json info_call = c;
    info_call["info_only"] = true;
    const dmc_result ri = run(s, info_call, ctx);
    c["stage"] = ri == DMC_OK ? "decode" : "header";
    const dmc_result r = run(s, c, ctx);
    if (std::string(result_name(r)) != c["expect"]) {
      std::fprintf(stderr, "%s: expected %s, got %s\n", c["file"].get<std::string>().c_str(),
                   c["expect"].get<std::string>().c_str(), result_name(r));
      ++bad;
    }
  }
  if (bad) return 1;

  Json manifest = {
      {"about", "Bitstream 2.0 streams that break one rejection rule of spec/bitstream.md section 12 each (as it "
                "applies to 2.x), and controls that must decode. Decoded against context.bin (DMCX, u32 V, u32 "
                "index count, indices, 3V float base positions) unless mesh is false (no indices, no base). "
                "Defaults: indices and base given, output buffer of info.output_floats (or 3 floats when the "
                "header is refused), default limits, except where a case says otherwise (limits: max_vertices, "
                "max_triangles, max_targets, max_basis_size, max_output_bytes, max_work_per_byte). Written by "
                "tests/robustness/make_malformed2.cpp; frozen."},
      {"context", "context.bin"},
      {"cases", cases}};
  std::string text = manifest.dump(1) + "\n";
  write_file("manifest.json", std::vector<uint8_t>(text.begin(), text.end()));
  std::printf("wrote %zu cases\n", cases.size());
  return 0;
}
