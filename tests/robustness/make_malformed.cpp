// Writes tests/malformed/: streams that break one rejection rule of
// spec/bitstream.md section 12 each (and a few that sit exactly on a limit
// and must decode), the mesh they are decoded against, and manifest.json
// with the dmc_result each must give. Run once; the files are then frozen:
//
//   cmake --build build --target dmc_make_malformed
//   build/tests/fuzz/dmc_make_malformed tests/malformed
//
// Streams are built with the library's own header writer and range coder,
// so every byte except the broken one is what a correct encoder writes.
//
// Since bitstream 2.0 encode_morph writes 2.0 streams, so this program no
// longer reproduces the frozen 1.0 corpus: do not run it on tests/malformed/.
// The 2.0 corpus (tests/malformed/v2.0/) is make_malformed2.cpp's.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/byte_io.h"
#include "common/format.h"
#include "common/int_coder.h"
#include "common/mesh_adjacency.h"
#include "common/range_coder.h"
#include "common/residual_coder.h"
#include "common/stream_header.h"
#include "common/temporal_coder.h"
#include "dmc/dmc_decode.h"
#include "dmc/dmc_encode.h"
#include "encode/basis_coder.h"
#include "encode/stream_writer.h"

using namespace dmc;
using Json = nlohmann::json;

namespace {

std::string out_dir;
Json cases = Json::array();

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

// The context mesh: a 4 x 4 vertex grid, 18 triangles, 4 targets of a wave.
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
  if (!st.ok) {
    std::fprintf(stderr, "encode: %s\n", st.message.c_str());
    std::exit(1);
  }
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
  if (r.code != DMC_OK) {
    std::fprintf(stderr, "split: %s\n", r.detail);
    std::exit(1);
  }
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

// A header with the given counts and section sizes, sections of zeros.
std::vector<uint8_t> synthetic(uint32_t V, uint32_t M, uint32_t T, uint32_t N, uint8_t strategy,
                               std::vector<uint32_t> sizes, uint32_t present = UINT32_MAX) {
  StreamHeader h;
  h.major = kMajorV1;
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
  if (present != UINT32_MAX) total = present;
  s.resize(s.size() + total, 0);
  seal_stream(s);
  return s;
}

std::vector<uint8_t> patched(std::vector<uint8_t> s, size_t at, uint8_t value, bool seal = true) {
  s[at] = value;
  if (seal) seal_stream(s);
  return s;
}

// The average section: step, order, then the 3T values as a temporal
// sequence (spec section 5).
std::vector<uint8_t> average_section(float step, uint8_t order, const std::vector<int32_t>& values) {
  std::vector<uint8_t> sec;
  put_f32(sec, step);
  put_u8(sec, order);
  std::vector<uint8_t> body;
  RangeEncoder enc(&body);
  TemporalModels models;
  if (!encode_temporal(enc, models, values.data(), uint32_t(values.size()), order)) std::exit(1);
  enc.finish();
  sec.insert(sec.end(), body.begin(), body.end());
  return sec;
}

// The basis section: N steps and orders, then N temporal sequences sharing
// one context (spec section 6).
std::vector<uint8_t> basis_section(const std::vector<float>& steps, const std::vector<uint8_t>& orders,
                                   const std::vector<std::vector<int32_t>>& values) {
  std::vector<uint8_t> sec;
  for (size_t j = 0; j < steps.size(); ++j) {
    put_f32(sec, steps[j]);
    put_u8(sec, orders[j]);
  }
  std::vector<uint8_t> body;
  RangeEncoder enc(&body);
  TemporalModels models;
  for (size_t j = 0; j < values.size(); ++j)
    if (!encode_temporal(enc, models, values[j].data(), uint32_t(values[j].size()), orders[j])) std::exit(1);
  enc.finish();
  sec.insert(sec.end(), body.begin(), body.end());
  return sec;
}

// Isolated vertices (M = 0, strategy 0): each vertex an optional reference
// (|refs|[v] >= 0 names one) and N seed values (spec section 10.1).
std::vector<uint8_t> isolated_stream(uint32_t V, uint32_t N, const std::vector<int64_t>& refs,
                                     const std::vector<int32_t>& seeds) {
  const uint32_t T = 1;
  Parts p;
  p.h.major = kMajorV1;
  p.h.strategy = kS0;
  p.h.cost = 1;
  p.h.predictor = kPredParallelogram;
  p.h.vertex_count = V;
  p.h.triangle_count = 0;
  p.h.target_count = T;
  p.h.basis_size = N;
  p.h.connectivity_hash = dmc_connectivity_hash(nullptr, 0);
  p.sec[kAverage] = average_section(0.5f, 0, {1, 2, 3});
  p.sec[kBasis] = basis_section(std::vector<float>(N, 0.25f), std::vector<uint8_t>(N, 0),
                                std::vector<std::vector<int32_t>>(N, {1, -1, 2}));
  RangeEncoder enc(&p.sec[kResiduals]);
  IntModel seed_models[4];
  BitModel reference;
  const int bits = reference_bits(V);
  for (uint32_t v = 0; v < V; ++v) {
    enc.encode(reference, refs[v] >= 0);
    if (refs[v] >= 0) enc.encode_direct(uint32_t(refs[v]), bits);
    for (uint32_t j = 0; j < N; ++j) encode_int(enc, seed_models[j], seeds[v * N + j]);
  }
  enc.finish();
  return join(p);
}

// A stream for the context mesh with the given feature values (strategy 0,
// parallelogram), written by the library's own stream writer.
std::vector<uint8_t> context_stream_with_features(const Context& ctx, const std::vector<uint8_t>& valid_s0,
                                                  const std::vector<int32_t>& features) {
  Parts v = split(valid_s0);
  const uint32_t V = ctx.mesh.vertex_count, M = uint32_t(ctx.mesh.indices.size() / 3);
  std::vector<uint32_t> tris(3 * M), pos(3 * M), offsets(V + 1);
  std::vector<uint64_t> sorted(3 * M);
  AdjacencyStorage st{tris.data(), sorted.data(), pos.data(), offsets.data()};
  Adjacency adj;
  build_adjacency(ctx.mesh.indices.data(), M, V, st, &adj);
  CodedBasis basis;
  basis.basis_size = v.h.basis_size;
  basis.average_section = v.sec[kAverage];
  basis.basis_section = v.sec[kBasis];
  StreamPlan plan;
  plan.header = v.h;
  plan.adjacency = &adj;
  plan.features = features.data();
  plan.base = ctx.mesh.base.data();
  plan.basis = &basis;
  return write_stream(plan);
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
  const Json no_mesh = {{"mesh", false}};

  // Controls: what the broken streams are made from decodes.
  add("valid-s2-geometric", valid, "DMC_OK", "control: the context stream (S2, geometric predictor)");
  add("valid-s0-parallelogram", valid_s0, "DMC_OK", "control: the context stream (S0, parallelogram)");
  add("size-average-empty", synthetic(3, 0, 1, 0, kS0, {0, 0, 0, 0}, 0), "DMC_ERR_CORRUPT",
      "section_size[0] < 5 (no average section)", no_mesh);
  {
    Parts p = v0;
    p.h.basis_size = 0;
    p.sec[kBasis].clear();
    p.sec[kFlags].clear();
    p.sec[kResiduals].clear();
    add("valid-no-basis-average-only", join(p), "DMC_OK", "control: N = 0, every vertex is the average");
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
  add("major-0", patched(valid, 4, 0), "DMC_ERR_UNSUPPORTED_VERSION", "major other than 1 or 2");
  add("major-2", patched(valid, 4, 2), "DMC_ERR_CORRUPT",
      "a 1.0 stream relabelled major 2 is read by 2.0 rules (section sizes of rANS bodies): corrupt");
  add("minor-9", patched(valid, 5, 9), "DMC_OK", "control: any minor of major 1 is accepted");
  add("flags-1", patched(valid, 6, 1), "DMC_ERR_CORRUPT", "flags not 0");
  add("flags-128", patched(valid, 6, 0x80), "DMC_ERR_CORRUPT", "flags not 0");
  add("strategy-4", patched(valid, 7, 4), "DMC_ERR_CORRUPT", "strategy above 3");
  add("cost-2", patched(valid, 8, 2), "DMC_ERR_CORRUPT", "cost above 1");
  add("predictor-2", patched(valid, 9, 2), "DMC_ERR_UNSUPPORTED_VERSION", "predictor above 1");
  add("predictor-255", patched(valid, 9, 255), "DMC_ERR_UNSUPPORTED_VERSION", "predictor above 1");
  add("quant-bits-any", patched(patched(valid, 10, 0x34), 11, 0x92), "DMC_OK",
      "control: quant_bits_q8 is informational");
  {
    std::vector<uint8_t> s(valid.begin(), valid.begin() + 24);
    s.push_back(0x90);  // V continues into nothing
    add("varint-cut", s, "DMC_ERR_TRUNCATED", "a varint cut short");
    s = std::vector<uint8_t>(valid.begin(), valid.begin() + vp.h.header_bytes - 1);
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

  // Caps (section 12, defaults).
  add("cap-vertices", synthetic((1u << 24) + 1, 0, 1, 0, kS0, {6, 0, 0, 0}), "DMC_ERR_LIMIT", "V above 2^24",
      no_mesh);
  add("cap-vertices-at-limit", synthetic(1u << 24, 0, 1, 0, kS0, {5, 0, 0, 0}), "DMC_OK",
      "control: V = 2^24 passes the cap (dmc_read_info only: 200 MB of output)",
      {{"mesh", false}, {"info_only", true}});
  add("cap-triangles", synthetic(3, (1u << 26) + 1, 1, 1, kS0, {6, 5, 0, 1}), "DMC_ERR_LIMIT", "M above 2^26",
      no_mesh);
  add("cap-targets", synthetic(3, 1, 4097, 1, kS0, {6, 5, 0, 1}), "DMC_ERR_LIMIT", "T above 4096", no_mesh);
  add("cap-basis", synthetic(3, 1, 4000, 1025, kS0, {6, 5, 0, 1}), "DMC_ERR_LIMIT", "N above 1024", no_mesh);
  add("cap-output", synthetic(1u << 24, 0, 64, 0, kS0, {6, 0, 0, 0}), "DMC_ERR_LIMIT",
      "output bytes 12 V T above 2^32", no_mesh);
  add("cap-work", synthetic(1000, 0, 1000, 100, kS0, {6, 0, 0, 0}), "DMC_ERR_LIMIT",
      "3 V T N above 2^22 x stream length", no_mesh);
  add("cap-work-lowered", valid, "DMC_ERR_LIMIT", "3 V T N above the caller's lowered work cap",
      {{"limits", {{"max_work_per_byte", 1}}}});
  add("cap-vertices-lowered", valid, "DMC_ERR_LIMIT", "V above the caller's lowered cap",
      {{"limits", {{"max_vertices", V - 1}}}});

  // Counts (section 3 rules).
  add("count-targets-0", synthetic(3, 0, 0, 0, kS0, {6, 0, 0, 0}), "DMC_ERR_CORRUPT", "T = 0", no_mesh);
  add("count-basis-above-3T", synthetic(3, 0, 1, 4, kS0, {6, 20, 0, 1}), "DMC_ERR_CORRUPT", "N > 3T", no_mesh);
  add("count-basis-without-vertices", synthetic(0, 0, 1, 1, kS0, {6, 5, 0, 1}), "DMC_ERR_CORRUPT",
      "N > 0 with V = 0", no_mesh);

  // Sections against the stream length.
  add("sections-past-end", std::vector<uint8_t>(valid.begin(), valid.end() - 1), "DMC_ERR_TRUNCATED",
      "sections longer than the stream");
  add("sections-past-end-synthetic", synthetic(3, 0, 1, 0, kS0, {600, 0, 0, 0}, 100), "DMC_ERR_TRUNCATED",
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

  // Section size rules (section 3).
  add("size-average-under-5", synthetic(3, 0, 1, 0, kS0, {4, 0, 0, 0}), "DMC_ERR_CORRUPT", "section_size[0] < 5",
      no_mesh);
  add("size-average-for-targets", synthetic(1, 0, 11000, 0, kS0, {5, 0, 0, 0}), "DMC_ERR_CORRUPT",
      "3T > 4096 (section_size[0] - 5 + 8)", {{"mesh", false}, {"limits", {{"max_targets", 16384}}}});
  add("size-sections-without-basis", synthetic(3, 0, 1, 0, kS0, {6, 0, 0, 1}), "DMC_ERR_CORRUPT",
      "N = 0 but a basis, flag or residual section", no_mesh);
  add("size-basis-under-5N", synthetic(3, 0, 1, 2, kS0, {6, 9, 0, 1}), "DMC_ERR_CORRUPT", "section_size[1] < 5N",
      no_mesh);
  add("size-basis-for-values", synthetic(1, 0, 4096, 3, kS0, {6, 15, 0, 1}), "DMC_ERR_CORRUPT",
      "3TN > 4096 (section_size[1] - 5N + 8)", no_mesh);
  add("size-residuals-for-features", synthetic(40000, 0, 1, 1, kS0, {6, 5, 0, 1}), "DMC_ERR_CORRUPT",
      "VN > 4096 (section_size[3] + 8)", no_mesh);
  add("size-flags-with-s0", synthetic(3, 0, 1, 1, kS0, {6, 6, 1, 1}), "DMC_ERR_CORRUPT",
      "strategy 0 with a flag section", no_mesh);
  add("size-no-flags-with-s2", synthetic(3, 0, 1, 1, kS2, {6, 6, 0, 1}), "DMC_ERR_CORRUPT",
      "strategy 1..3 without a flag section", no_mesh);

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

  // Decoded values outside [-2^24, 2^24] (sections 5, 6, 10), and on it.
  {
    const int32_t kMax = int32_t(kMaxCodedMagnitude);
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
    std::vector<std::vector<int32_t>> b(N, std::vector<int32_t>(3 * T, 1));
    b[N - 1][3 * T - 1] = -kMax - 1;
    p = vp;
    std::vector<float> steps;
    std::vector<uint8_t> orders;
    for (uint32_t j = 0; j < N; ++j) {
      ByteReader r(p.sec[kBasis].data() + 5 * j, 5);
      steps.push_back(r.f32());
      orders.push_back(1);
    }
    p.sec[kBasis] = basis_section(steps, orders, b);
    add("value-basis", join(p), "DMC_ERR_CORRUPT", "a decoded value outside [-2^24, 2^24] (last basis value)");
    b[N - 1][3 * T - 1] = -kMax;
    p.sec[kBasis] = basis_section(steps, orders, b);
    add("value-basis-at-limit", join(p), "DMC_OK", "control: a basis value of -2^24 is valid");

    add("value-feature-seed", isolated_stream(3, 1, {-1, -1, -1}, {5, kMax + 1, 0}), "DMC_ERR_CORRUPT",
        "a decoded value outside [-2^24, 2^24] (a seed feature)", {{"mesh", false}});
    add("value-feature-seed-at-limit", isolated_stream(3, 1, {-1, -1, -1}, {5, -kMax, 0}), "DMC_OK",
        "control: isolated vertices with a feature of -2^24", {{"mesh", false}});
    std::vector<int32_t> f(size_t(V) * N, 0);
    f[size_t(V - 1) * N + 1] = kMax + 1;  // the grid's last vertex is reached through a gate
    add("value-feature-gate", context_stream_with_features(ctx, valid_s0, f), "DMC_ERR_CORRUPT",
        "a decoded value outside [-2^24, 2^24] (a gate-predicted feature)");
    f[size_t(V - 1) * N + 1] = kMax;
    add("value-feature-gate-at-limit", context_stream_with_features(ctx, valid_s0, f), "DMC_OK",
        "control: a gate-predicted feature of 2^24");
  }

  // Reference vertices (section 10.1).
  add("reference-valid", isolated_stream(3, 2, {-1, 0, 1}, {1, 2, 3, 4, 5, 6}), "DMC_OK",
      "control: references to decoded vertices", {{"mesh", false}});
  add("reference-not-below-V", isolated_stream(3, 2, {-1, 3, -1}, {1, 2, 3, 4, 5, 6}), "DMC_ERR_CORRUPT",
      "a bad reference vertex (index >= V)", {{"mesh", false}});
  add("reference-not-decoded", isolated_stream(3, 2, {-1, 2, -1}, {1, 2, 3, 4, 5, 6}), "DMC_ERR_CORRUPT",
      "a bad reference vertex (not decoded yet)", {{"mesh", false}});
  add("reference-itself", isolated_stream(3, 2, {0, -1, -1}, {1, 2, 3, 4, 5, 6}), "DMC_ERR_CORRUPT",
      "a bad reference vertex (the vertex itself)", {{"mesh", false}});

  // Section bodies not consumed exactly, or a first byte other than 0
  // (section 4.1), in each section.
  {
    struct Sec {
      int id;
      const char* name;
      size_t body;  // offset of the range-coded body
    };
    const Sec secs[] = {{kAverage, "average", 5}, {kBasis, "basis", 5 * size_t(N)}, {kFlags, "flags", 0},
                        {kResiduals, "residuals", 0}};
    for (const Sec& s : secs) {
      std::string n = s.name;
      Parts p = vp;
      p.sec[s.id].push_back(0);
      add("body-" + n + "-extra-byte", join(p), "DMC_ERR_CORRUPT", "a section body not consumed exactly (" + n +
          ": one byte too many)");
      p = vp;
      p.sec[s.id].pop_back();
      add("body-" + n + "-short", join(p), "DMC_ERR_CORRUPT", "a section body not consumed exactly (" + n +
          ": one byte short)");
      p = vp;
      p.sec[s.id][s.body] = 1;
      add("body-" + n + "-first-byte", join(p), "DMC_ERR_CORRUPT", "a section body whose first byte is not 0 (" +
          n + ")");
    }
    Parts p = v0;
    p.sec[kResiduals].push_back(0);
    add("body-residuals-extra-byte-s0", join(p), "DMC_ERR_CORRUPT",
        "a section body not consumed exactly (residuals, strategy 0)");
  }

  // Self-check against this decoder, and the stage each case fails in:
  // "header" when dmc_read_info refuses it too (with the same code).
  Context check = ctx;
  int bad = 0;
  for (Json& c : cases) {
    std::vector<uint8_t> s;
    {
      std::FILE* f = std::fopen((out_dir + "/" + c["file"].get<std::string>()).c_str(), "rb");
      int ch;
      while ((ch = std::fgetc(f)) != EOF) s.push_back(uint8_t(ch));
      std::fclose(f);
    }
    dmc_limits lim;
    dmc_default_limits(&lim);
    if (c.contains("limits"))
      for (auto it = c["limits"].begin(); it != c["limits"].end(); ++it) {
        if (it.key() == "max_vertices") lim.max_vertices = it->get<uint32_t>();
        if (it.key() == "max_targets") lim.max_targets = it->get<uint32_t>();
        if (it.key() == "max_work_per_byte") lim.max_work_per_byte = it->get<uint64_t>();
      }
    dmc_info info;
    dmc_result ri = dmc_read_info(s.empty() ? nullptr : s.data(), s.size(), &lim, &info, nullptr);
    c["stage"] = ri == DMC_OK ? "decode" : "header";
    dmc_result r = ri;
    if (ri == DMC_OK && !c.value("info_only", false)) {
      bool mesh = c.value("mesh", true);
      std::vector<float> out(info.output_floats + 1);
      dmc_decode_params p = {};
      p.indices = mesh && c.value("indices", true) ? check.mesh.indices.data() : nullptr;
      p.index_count = p.indices ? check.mesh.indices.size() : 0;
      p.base_positions = mesh && c.value("base", true) ? check.mesh.base.data() : nullptr;
      p.targets = out.data();
      p.target_floats = info.output_floats - (c.value("targets", "") == "short" ? 1 : 0);
      p.limits = &lim;
      r = dmc_decode(s.data(), s.size(), &p);
    }
    if (std::string(result_name(r)) != c["expect"]) {
      std::fprintf(stderr, "%s: expected %s, got %s\n", c["file"].get<std::string>().c_str(),
                   c["expect"].get<std::string>().c_str(), result_name(r));
      ++bad;
    }
  }
  if (bad) return 1;

  Json manifest = {
      {"about", "Streams that break one rejection rule of spec/bitstream.md section 12 each, and controls that "
                "must decode. Decoded against context.bin (DMCX, u32 V, u32 index count, indices, 3V float base "
                "positions) unless mesh is false (no indices, no base). Defaults: indices and base given, output "
                "buffer of info.output_floats (or 3 floats when the header is refused), default limits, except "
                "where a case says otherwise. Written by tests/robustness/make_malformed.cpp; frozen."},
      {"context", "context.bin"},
      {"cases", cases}};
  std::string text = manifest.dump(1) + "\n";
  write_file("manifest.json", std::vector<uint8_t>(text.begin(), text.end()));
  std::printf("wrote %zu cases\n", cases.size());
  return 0;
}
