// Decoder limits (issue 5): counts a stream's bytes cannot hold are refused,
// the caps of dmc_limits hold and can be lowered, and whatever a small
// stream claims, the memory and work it can make the decoder spend stay
// within decoder_bounds.h, for bitstreams 1.x and 2.x (tests named ...2).
// Deterministic: sizes and counts are asserted, never wall-clock time.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <random>
#include <vector>

#include "common/byte_io.h"
#include "common/format.h"
#include "common/int_coder.h"
#include "common/range_coder.h"
#include "common/rans_coder.h"
#include "common/stream_header.h"
#include "common/temporal_coder.h"
#include "common/token_coder.h"
#include "decoder_bounds.h"
#include "dmc/dmc_decode.h"

namespace dmc {
namespace {

namespace fs = std::filesystem;

dmc_limits defaults() {
  dmc_limits l;
  dmc_default_limits(&l);
  return l;
}

// A sealed stream with this header and |body| bytes of sections (zeros);
// section sizes as given.
std::vector<uint8_t> stream_with(StreamHeader h, uint8_t major = kMajorV1) {
  h.major = major;
  std::vector<uint8_t> s;
  write_header(h, s);
  uint64_t body = 0;
  for (uint32_t z : h.section_size) body += z;
  s.resize(s.size() + body, 0);
  seal_stream(s);
  return s;
}

// The headers that claim the most a |size|-byte stream may: every count as
// large as the section-size rules let the bytes justify, for every split of
// the bytes between the sections, every strategy, and V, T, N balanced in
// different ways; plus random ones.
std::vector<std::vector<uint8_t>> greedy_headers(uint32_t size, std::mt19937& rng, const dmc_limits& lim) {
  std::vector<std::vector<uint8_t>> out;
  const uint64_t D = bounds::kDecisionsPerByte;
  for (int trial = 0; trial < 400; ++trial) {
    StreamHeader h;
    h.strategy = uint8_t(trial % 4);
    h.cost = 1;
    const uint32_t body = size - 48;  // room for the header's varints
    uint32_t s1 = 0, s2 = 0, s3 = 0;
    uint32_t N = trial % 5 == 0 ? 0 : 1u << (rng() % 11);  // 0, 1 .. 1024
    uint32_t s0 = 5 + rng() % (body / 4);
    if (N > 0) {
      s1 = std::min<uint32_t>(body - s0 - 2, 5 * N + rng() % (body / 2 + 1));
      if (s1 < 5 * N) N = s1 / 5;
      s2 = h.strategy == kS0 ? 0 : 1;
      s3 = body - s0 - s1 - s2;
    }
    if (N == 0) s0 = body;
    // T as large as the average and basis sections allow, V as the
    // residuals allow.
    uint64_t T = std::min<uint64_t>(4096, D * (s0 - 5 + 8) / 3);
    if (N > 0) T = std::min<uint64_t>(T, D * (s1 - 5 * N + 8) / (3 * uint64_t(N)));
    if (N > 3 * T) N = uint32_t(3 * T);
    uint64_t V = N > 0 ? D * (uint64_t(s3) + 8) / N : (1u << 24) >> (rng() % 12);
    V = std::min<uint64_t>(V, 1u << 24);
    if (trial % 3 == 1) V >>= rng() % 8;
    if (trial % 3 == 2) T >>= rng() % 8;
    // Within the caps, when asked to be.
    V = std::min<uint64_t>(V, lim.max_vertices);
    T = std::min<uint64_t>(T, lim.max_targets);
    if (N > lim.max_basis_size) N = lim.max_basis_size;
    while (V > 0 && (12 * V * std::max<uint64_t>(T, 1) > lim.max_output_bytes ||
                     3 * V * std::max<uint64_t>(T, 1) * N > lim.max_work_per_byte * size))
      V = V * 7 / 8;
    if (V == 0 && N > 0) V = 1;
    h.vertex_count = uint32_t(V);
    h.target_count = uint32_t(std::max<uint64_t>(T, 1));
    h.basis_size = N;
    h.triangle_count = trial % 2 ? 0 : uint32_t((1u << 26) >> (rng() % 16));
    h.section_size[kAverage] = s0;
    h.section_size[kBasis] = s1;
    h.section_size[kFlags] = s2;
    h.section_size[kResiduals] = s3;
    out.push_back(stream_with(h));
  }
  return out;
}

// The same for 2.x: every count as large as 2.x's section-size rules let
// the bytes justify (16384 symbols per byte of a rANS body, V but not V x N
// bounded by the residual bytes), rANS bodies of at least 4 bytes and even
// length.
std::vector<std::vector<uint8_t>> greedy_headers2(uint32_t size, std::mt19937& rng, const dmc_limits& lim) {
  std::vector<std::vector<uint8_t>> out;
  const uint64_t S = bounds::kSymbolsPerByte2;
  for (int trial = 0; trial < 400; ++trial) {
    StreamHeader h;
    h.strategy = uint8_t(trial % 4);
    h.cost = 1;
    const uint32_t body = size - 48;  // room for the header's varints
    uint32_t s1 = 0, s2 = 0, s3 = 0;
    uint32_t N = trial % 5 == 0 ? 0 : 1u << (rng() % 11);  // 0, 1 .. 1024
    uint32_t s0 = 9 + 2 * (rng() % (body / 8));
    if (N > 0) {
      if (5 * N + 4 + s0 + 8 > body) N = (body - s0 - 8 - 4) / 5;
      s1 = 5 * N + 4 + 2 * (rng() % ((body - s0 - 8 - 5 * N - 4) / 4 + 1));
      s2 = h.strategy == kS0 ? 0 : 4;
      s3 = (body - s0 - s1 - s2) & ~1u;
    }
    if (N == 0) s0 = body | 1;
    uint64_t T = std::min<uint64_t>(4096, S * (s0 - 5 + 8) / 3);
    if (N > 0) T = std::min<uint64_t>(T, S * (s1 - 5 * N + 8) / (3 * uint64_t(N)));
    if (N > 3 * T) N = uint32_t(3 * T);  // (then s1 - 5N may be odd: refused, and counted as such)
    uint64_t V = N > 0 ? S * (uint64_t(s3) + 8) : (1u << 24) >> (rng() % 12);
    V = std::min<uint64_t>(V, 1u << 24);
    if (trial % 3 == 1) V >>= rng() % 8;
    if (trial % 3 == 2) T >>= rng() % 8;
    V = std::min<uint64_t>(V, lim.max_vertices);
    T = std::min<uint64_t>(T, lim.max_targets);
    if (N > lim.max_basis_size) N = lim.max_basis_size;
    while (V > 0 && (12 * V * std::max<uint64_t>(T, 1) > lim.max_output_bytes ||
                     3 * V * std::max<uint64_t>(T, 1) * N > lim.max_work_per_byte * size))
      V = V * 7 / 8;
    if (V == 0 && N > 0) V = 1;
    h.vertex_count = uint32_t(V);
    h.target_count = uint32_t(std::max<uint64_t>(T, 1));
    h.basis_size = N;
    h.triangle_count = trial % 2 ? 0 : uint32_t((1u << 26) >> (rng() % 16));
    h.section_size[kAverage] = s0;
    h.section_size[kBasis] = s1;
    h.section_size[kFlags] = s2;
    h.section_size[kResiduals] = s3;
    out.push_back(stream_with(h, kMajor));
  }
  return out;
}

TEST(Limits, SmallStreamsClaimLittle) {
  std::mt19937 rng(1);
  const dmc_limits lim = defaults();
  uint64_t max_scratch_no_triangles = 0, accepted = 0;
  for (uint32_t size : {200u, 1024u}) {
    for (const auto& s : greedy_headers(size, rng, lim)) {
      dmc_info info;
      if (dmc_read_info(s.data(), s.size(), nullptr, &info, nullptr) != DMC_OK) continue;
      ++accepted;
      const char* broken = bounds::check(info, s.size(), lim);
      EXPECT_EQ(broken, nullptr) << broken;
      if (info.basis_size == 0 || info.triangle_count == 0)
        max_scratch_no_triangles = std::max(max_scratch_no_triangles, info.scratch_bytes);
      // The work and output caps are those of the spec (section 12).
      EXPECT_LE(3 * uint64_t(info.vertex_count) * info.target_count * info.basis_size, (uint64_t(1) << 22) * s.size());
      EXPECT_LE(info.output_bytes, uint64_t(1) << 32);
    }
  }
  EXPECT_GT(accepted, 100u);  // the generator does reach the limits
  // A 1 KB stream never makes the decoder reserve more than 256 MB, apart
  // from 128 bytes per triangle it checks against the caller's indices
  // (3M of them, hash-verified) before allocating anything.
  EXPECT_LE(max_scratch_no_triangles, bounds::max_scratch(1024, 0));
  EXPECT_LE(bounds::max_scratch(1024, 0), uint64_t(256) << 20);
  RecordProperty("max_scratch_bytes_1k", std::to_string(max_scratch_no_triangles));
}

// 2.x: the same greedy headers obey the 2.x bounds. V x N is bounded only
// through the work cap there (a gate vertex that codes no component group
// is one symbol), so the decoder's memory per stream byte is larger than
// under 1.x: the test records the largest scratch a 1 KB stream without
// triangles claims, checks it against the documented bound, and that the
// generator does claim more features than 1.x's rule would allow.
TEST(Limits, SmallStreamsClaimLittle2) {
  std::mt19937 rng(1);
  const dmc_limits lim = defaults();
  uint64_t max_scratch_no_triangles = 0, accepted = 0, beyond_1x = 0, max_features = 0;
  for (uint32_t size : {200u, 1024u}) {
    for (const auto& s : greedy_headers2(size, rng, lim)) {
      dmc_info info;
      if (dmc_read_info(s.data(), s.size(), nullptr, &info, nullptr) != DMC_OK) continue;
      ++accepted;
      EXPECT_EQ(info.bitstream_major, 2u);
      const char* broken = bounds::check(info, s.size(), lim);
      EXPECT_EQ(broken, nullptr) << broken;
      const uint64_t VN = uint64_t(info.vertex_count) * info.basis_size;
      if (info.basis_size > 0 && VN > bounds::kDecisionsPerByte * (info.section_bytes[DMC_SECTION_RESIDUALS] + 8))
        ++beyond_1x;
      if (info.basis_size == 0 || info.triangle_count == 0) {
        max_scratch_no_triangles = std::max(max_scratch_no_triangles, info.scratch_bytes);
        max_features = std::max(max_features, VN);
      }
      EXPECT_LE(3 * uint64_t(info.vertex_count) * info.target_count * info.basis_size, (uint64_t(1) << 22) * s.size());
      EXPECT_LE(info.output_bytes, uint64_t(1) << 32);
    }
  }
  EXPECT_GT(accepted, 100u);
  EXPECT_GT(beyond_1x, 10u);  // 2.x headers claim what 1.x's V N rule refused
  EXPECT_LE(max_scratch_no_triangles, bounds::max_scratch2(1024, 0, lim.max_work_per_byte));
  // The documented 2.x bound: about 4 GB for a 1 KB stream (V N up to
  // 2^18 per byte, 12 bytes each; 48 bytes per vertex, V up to 16384 per
  // byte), against 1.x's 200 MB.
  EXPECT_LE(bounds::max_scratch2(1024, 0, lim.max_work_per_byte), uint64_t(4200) << 20);
  EXPECT_GT(max_scratch_no_triangles, bounds::max_scratch(1024, 0));  // more than 1.x's bound: measured, reported
  RecordProperty("max_scratch_bytes_1k_v2", std::to_string(max_scratch_no_triangles));
  RecordProperty("max_features_1k_v2", std::to_string(max_features));
  std::printf("2.x, 1 KB streams without triangles: scratch up to %llu bytes, V N up to %llu (bound %llu bytes)\n",
              (unsigned long long)max_scratch_no_triangles, (unsigned long long)max_features,
              (unsigned long long)bounds::max_scratch2(1024, 0, lim.max_work_per_byte));
}

// Triangles cost scratch only once the caller has shown the 3M indices: a
// header claiming 2^26 triangles is refused before any allocation (here a
// 16-byte caller scratch buffer would be reported too small if reached).
void triangles_need_the_callers_indices(uint8_t major) {
  StreamHeader h;
  h.strategy = kS0;
  h.cost = 1;
  h.vertex_count = 3;
  h.triangle_count = 1u << 26;
  h.target_count = 1;
  h.basis_size = 1;
  h.section_size[kAverage] = major >= 2 ? 9 : 6;
  h.section_size[kBasis] = major >= 2 ? 9 : 6;
  h.section_size[kResiduals] = 4;
  std::vector<uint8_t> s = stream_with(h, major);
  dmc_info info;
  ASSERT_EQ(dmc_read_info(s.data(), s.size(), nullptr, &info, nullptr), DMC_OK);
  EXPECT_GT(info.scratch_bytes, uint64_t(1) << 32);  // what 2^26 triangles would need
  uint32_t idx[3] = {0, 1, 2};
  float out[9];
  alignas(16) uint8_t scratch[16];
  dmc_decode_params p = {};
  p.indices = idx;
  p.index_count = 3;
  p.targets = out;
  p.target_floats = 9;
  p.scratch = scratch;
  p.scratch_size = sizeof scratch;
  EXPECT_EQ(dmc_decode(s.data(), s.size(), &p), DMC_ERR_CONNECTIVITY_MISMATCH);
  // The caller's cap refuses it outright.
  dmc_limits lim = defaults();
  lim.max_triangles = 1u << 20;
  EXPECT_EQ(dmc_read_info(s.data(), s.size(), &lim, &info, nullptr), DMC_ERR_LIMIT);
}

TEST(Limits, TrianglesNeedTheCallersIndices) { triangles_need_the_callers_indices(kMajorV1); }
TEST(Limits, TrianglesNeedTheCallersIndices2) { triangles_need_the_callers_indices(kMajor); }

// Without a basis every vertex is the average: V is bounded only by the
// output caps, and costs the decoder no memory.
void vertices_without_basis_cost_no_scratch(uint8_t major) {
  StreamHeader h;
  h.strategy = kS0;
  h.cost = 1;
  h.vertex_count = 1u << 24;
  h.target_count = 16;
  h.section_size[kAverage] = major >= 2 ? 9 : 8;
  std::vector<uint8_t> s = stream_with(h, major);
  dmc_info info;
  ASSERT_EQ(dmc_read_info(s.data(), s.size(), nullptr, &info, nullptr), DMC_OK);
  EXPECT_EQ(bounds::check(info, s.size(), defaults()), nullptr);
  EXPECT_LE(info.scratch_bytes, bounds::max_scratch(s.size(), 0));
  EXPECT_LE(info.scratch_bytes, uint64_t(64) << 10);
  EXPECT_EQ(info.output_bytes, uint64_t(12) << 28);
  // The output is the caller's to cap.
  dmc_limits lim = defaults();
  lim.max_output_bytes = uint64_t(64) << 20;
  EXPECT_EQ(dmc_read_info(s.data(), s.size(), &lim, &info, nullptr), DMC_ERR_LIMIT);
}

TEST(Limits, VerticesWithoutBasisCostNoScratch) { vertices_without_basis_cost_no_scratch(kMajorV1); }
TEST(Limits, VerticesWithoutBasisCostNoScratch2) { vertices_without_basis_cost_no_scratch(kMajor); }

// Lowered caps hold for every header the generator makes.
void lowered_caps_hold(uint8_t major) {
  std::mt19937 rng(2);
  dmc_limits lim = defaults();
  lim.max_vertices = 1u << 16;
  lim.max_triangles = 1u << 17;
  lim.max_targets = 256;
  lim.max_basis_size = 64;
  lim.max_output_bytes = uint64_t(16) << 20;
  lim.max_work_per_byte = 1u << 12;
  int accepted = 0;
  for (const auto& s : major >= 2 ? greedy_headers2(1024, rng, lim) : greedy_headers(1024, rng, lim)) {
    dmc_info info;
    dmc_result r = dmc_read_info(s.data(), s.size(), &lim, &info, nullptr);
    if (r != DMC_OK) continue;
    ++accepted;
    EXPECT_EQ(bounds::check(info, s.size(), lim), nullptr);
    float out[3];
    dmc_decode_params p = {};
    p.targets = out;
    p.target_floats = 3;
    p.limits = &lim;
    EXPECT_NE(dmc_decode(s.data(), s.size(), &p), DMC_ERR_LIMIT);
    // The scratch a caller would hand over, at most the lowered bound.
    EXPECT_LE(info.scratch_bytes, major >= 2 ? bounds::max_scratch2(s.size(), info.triangle_count, lim.max_work_per_byte)
                                             : bounds::max_scratch(s.size(), info.triangle_count));
  }
  EXPECT_GT(accepted, 50);
}

TEST(Limits, LoweredCapsHold) { lowered_caps_hold(kMajorV1); }
TEST(Limits, LoweredCapsHold2) { lowered_caps_hold(kMajor); }

// Caps raised as far as they go: products that no longer fit 64 bits are
// refused rather than wrapped (V = T = 2^31 once gave an output of 0 bytes).
void raised_caps_do_not_overflow(uint8_t major) {
  dmc_limits lim;
  lim.max_vertices = UINT32_MAX;
  lim.max_triangles = UINT32_MAX;
  lim.max_targets = UINT32_MAX;
  lim.max_basis_size = UINT32_MAX;
  lim.max_output_bytes = UINT64_MAX;
  lim.max_work_per_byte = UINT64_MAX;
  struct Case {
    uint32_t V, M, T, N;
  } cases[] = {{1u << 31, 0, 1u << 31, 0}, {UINT32_MAX, 0, UINT32_MAX, 0}, {1u << 31, 0, 1u << 30, 1u << 30},
               {3, UINT32_MAX, 1, 1}, {3, (UINT32_MAX - 1) / 6 + 1, 1, 1}};
  for (const Case& c : cases) {
    StreamHeader h;
    h.strategy = kS0;
    h.cost = 1;
    h.vertex_count = c.V;
    h.triangle_count = c.M;
    h.target_count = c.T;
    h.basis_size = c.N;
    h.section_size[kAverage] = major >= 2 ? 9 : 6;
    std::vector<uint8_t> s = stream_with(h, major);
    dmc_info info;
    EXPECT_EQ(dmc_read_info(s.data(), s.size(), &lim, &info, nullptr), DMC_ERR_LIMIT)
        << c.V << " " << c.M << " " << c.T << " " << c.N;
  }
}

TEST(Limits, RaisedCapsDoNotOverflow) { raised_caps_do_not_overflow(kMajorV1); }
TEST(Limits, RaisedCapsDoNotOverflow2) { raised_caps_do_not_overflow(kMajor); }

// The most a valid stream of about 1.4 KB can ask for under the default
// caps of spec section 12: 87381 isolated vertices, 4096 targets, N = 4, all
// features zero: 2^32 output bytes and 2^32 multiply-adds (about a second of
// decoding on one core, measured, not asserted). It is valid, so the
// defaults accept it; a caller that cannot afford that lowers the caps, and
// the decoder's own memory stays small either way.
std::vector<uint8_t> hostile_but_valid() {
  const uint32_t V = 87381, T = 4096, N = 4;
  StreamHeader h;
  h.major = kMajorV1;
  h.strategy = kS0;
  h.cost = 1;
  h.vertex_count = V;
  h.target_count = T;
  h.basis_size = N;
  h.connectivity_hash = dmc_connectivity_hash(nullptr, 0);
  std::vector<uint8_t> avg, basis, res;
  put_f32(avg, 0.01f);
  put_u8(avg, 0);
  {
    std::vector<int32_t> zero(3 * T, 0);
    RangeEncoder e(&avg);
    TemporalModels m;
    encode_temporal(e, m, zero.data(), 3 * T, 0);
    e.finish();
  }
  for (uint32_t j = 0; j < N; ++j) {
    put_f32(basis, 0.01f);
    put_u8(basis, 0);
  }
  {
    std::mt19937 rng(1);  // incompressible values make the stream long enough for the work cap
    RangeEncoder e(&basis);
    TemporalModels m;
    for (uint32_t j = 0; j < N; ++j) {
      std::vector<int32_t> v(3 * T, 1);
      if (j == 0)
        for (int i = 0; i < 330; ++i) v[size_t(i)] = int32_t(rng() % (1u << 20)) - (1 << 19);
      encode_temporal(e, m, v.data(), 3 * T, 0);
    }
    e.finish();
  }
  {
    RangeEncoder e(&res);
    IntModel seeds[N];
    BitModel reference;
    for (uint32_t v = 0; v < V; ++v) {
      e.encode(reference, 0);
      for (uint32_t j = 0; j < N; ++j) encode_int(e, seeds[j], 0);
    }
    e.finish();
  }
  h.section_size[kAverage] = uint32_t(avg.size());
  h.section_size[kBasis] = uint32_t(basis.size());
  h.section_size[kResiduals] = uint32_t(res.size());
  std::vector<uint8_t> s;
  write_header(h, s);
  for (const auto* sec : {&avg, &basis, &res}) s.insert(s.end(), sec->begin(), sec->end());
  seal_stream(s);
  return s;
}

TEST(Limits, HostileButValidStream) {
  std::vector<uint8_t> s = hostile_but_valid();
  EXPECT_LT(s.size(), 1500u);
  dmc_info info;
  ASSERT_EQ(dmc_read_info(s.data(), s.size(), nullptr, &info, nullptr), DMC_OK);
  EXPECT_GT(info.output_bytes, (uint64_t(4) << 30) - (uint64_t(1) << 20));  // what the caller would allocate
  EXPECT_GT(3 * uint64_t(info.vertex_count) * info.target_count * info.basis_size,
            (uint64_t(4) << 30) - (uint64_t(1) << 20));
  EXPECT_EQ(bounds::check(info, s.size(), defaults()), nullptr);
  EXPECT_LT(info.scratch_bytes, uint64_t(16) << 20);  // the decoder's own memory
  // What a caller decoding untrusted files might set instead.
  dmc_limits lim = defaults();
  lim.max_output_bytes = uint64_t(256) << 20;
  EXPECT_EQ(dmc_read_info(s.data(), s.size(), &lim, &info, nullptr), DMC_ERR_LIMIT);
  lim = defaults();
  lim.max_work_per_byte = uint64_t(1) << 16;
  EXPECT_EQ(dmc_read_info(s.data(), s.size(), &lim, &info, nullptr), DMC_ERR_LIMIT);
}

// The same stream in 2.x: its rANS bodies are smaller, so the basis carries
// a little more incompressible data to pay for the work cap.
std::vector<uint8_t> hostile_but_valid2() {
  const uint32_t V = 87381, T = 4096, N = 4;
  StreamHeader h;
  h.major = kMajor;
  h.strategy = kS0;
  h.cost = 1;
  h.vertex_count = V;
  h.target_count = T;
  h.basis_size = N;
  h.connectivity_hash = dmc_connectivity_hash(nullptr, 0);
  std::vector<uint8_t> avg, basis, res;
  put_f32(avg, 0.01f);
  put_u8(avg, 0);
  {
    std::vector<int32_t> zero(3 * T, 0);
    RansEncoder e;
    TemporalModels2 m;
    encode_temporal2(e, m, zero.data(), 3 * T, 0);
    e.finish(&avg);
  }
  for (uint32_t j = 0; j < N; ++j) {
    put_f32(basis, 0.01f);
    put_u8(basis, 0);
  }
  {
    std::mt19937 rng(1);
    RansEncoder e;
    TemporalModels2 m;
    for (uint32_t j = 0; j < N; ++j) {
      std::vector<int32_t> v(3 * T, 1);
      if (j == 0)
        for (int i = 0; i < 270; ++i) v[size_t(i)] = int32_t(rng() % (1u << 20)) - (1 << 19);
      encode_temporal2(e, m, v.data(), 3 * T, 0);
    }
    e.finish(&basis);
  }
  {
    RansEncoder e;
    std::vector<SymbolModel> seeds(N);
    std::vector<BitModel> signs(N);
    BitModel reference;
    for (uint32_t v = 0; v < V; ++v) {
      e.put_bit(reference, 0);
      for (uint32_t j = 0; j < N; ++j) put_token_int(e, seeds[j], signs[j], 0);
    }
    e.finish(&res);
  }
  h.section_size[kAverage] = uint32_t(avg.size());
  h.section_size[kBasis] = uint32_t(basis.size());
  h.section_size[kResiduals] = uint32_t(res.size());
  std::vector<uint8_t> s;
  write_header(h, s);
  for (const auto* sec : {&avg, &basis, &res}) s.insert(s.end(), sec->begin(), sec->end());
  seal_stream(s);
  return s;
}

TEST(Limits, HostileButValidStream2) {
  std::vector<uint8_t> s = hostile_but_valid2();
  EXPECT_LT(s.size(), 1500u);
  dmc_info info;
  ASSERT_EQ(dmc_read_info(s.data(), s.size(), nullptr, &info, nullptr), DMC_OK);
  EXPECT_EQ(info.bitstream_major, 2u);
  EXPECT_GT(info.output_bytes, (uint64_t(4) << 30) - (uint64_t(1) << 20));
  EXPECT_GT(3 * uint64_t(info.vertex_count) * info.target_count * info.basis_size,
            (uint64_t(4) << 30) - (uint64_t(1) << 20));
  EXPECT_EQ(bounds::check(info, s.size(), defaults()), nullptr);
  EXPECT_LT(info.scratch_bytes, uint64_t(16) << 20);
  dmc_limits lim = defaults();
  lim.max_output_bytes = uint64_t(256) << 20;
  EXPECT_EQ(dmc_read_info(s.data(), s.size(), &lim, &info, nullptr), DMC_ERR_LIMIT);
  lim = defaults();
  lim.max_work_per_byte = uint64_t(1) << 16;
  EXPECT_EQ(dmc_read_info(s.data(), s.size(), &lim, &info, nullptr), DMC_ERR_LIMIT);
}

// Every stream the fuzzer kept and every malformed stream obeys the bounds.
TEST(Limits, SavedStreamsObeyTheBounds) {
  const dmc_limits lim = defaults();
  size_t n = 0;
  for (const char* d : {"/fuzz/corpus/decode", "/malformed", "/malformed/v2.0"}) {
    for (const auto& e : fs::directory_iterator(std::string(DMC_TESTS_DIR) + d)) {
      if (!e.is_regular_file() || e.path().extension() == ".json" || e.path().extension() == ".py") continue;
      std::ifstream f(e.path(), std::ios::binary);
      std::vector<uint8_t> s((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
      // Fuzzer-made streams carry no valid CRC (the fuzz build skips it).
      if (s.size() >= kFixedHeaderBytes && std::equal(kMagic, kMagic + 4, s.begin())) seal_stream(s);
      dmc_info info;
      if (s.empty() || dmc_read_info(s.data(), s.size(), nullptr, &info, nullptr) != DMC_OK) continue;
      EXPECT_EQ(bounds::check(info, s.size(), lim), nullptr) << e.path();
      ++n;
    }
  }
  EXPECT_GT(n, 10u);
}

}  // namespace
}  // namespace dmc
