// Hostile and damaged streams: every one is rejected with an error code,
// none crashes (run under the sanitizer build too), and limits hold before
// any allocation.
#include <gtest/gtest.h>

#include <chrono>
#include <random>

#include "common/crc32.h"
#include "common/format.h"
#include "common/stream_header.h"
#include "dmc/dmc_decode.h"
#include "dmc/dmc_encode.h"
#include "test_meshes.h"

namespace dmc {
namespace {

struct Fixture {
  MorphPrimitive mesh = test::wave_grid(10, 12);
  std::vector<uint8_t> stream;
  Fixture() {
    EncodeOptions o;
    o.error_pct = 0.05;
    EXPECT_TRUE(encode_morph(mesh, o, &stream, nullptr).ok);
  }
  dmc_result decode(const std::vector<uint8_t>& s, const dmc_limits* lim = nullptr,
                    const char** detail = nullptr) const {
    // Exact-size copies so AddressSanitizer sees any over-read.
    std::vector<uint8_t> copy(s);
    std::vector<float> out(size_t(mesh.vertex_count) * mesh.target_count() * 3);
    dmc_decode_params p = {};
    p.indices = mesh.indices.data();
    p.index_count = mesh.indices.size();
    p.base_positions = mesh.base.data();
    p.targets = out.data();
    p.target_floats = out.size();
    p.limits = lim;
    dmc_result r = dmc_decode(copy.empty() ? nullptr : copy.data(), copy.size(), &p);
    if (detail) *detail = p.error_detail;
    if (r != DMC_OK) {
      EXPECT_NE(p.error_detail, nullptr);
    }
    return r;
  }
};

// zlib's CRC-32, whatever the lengths and alignments the 8-byte slices meet.
TEST(Stream, Crc32MatchesZlib) {
  const char* check = "123456789";
  EXPECT_EQ(crc32_update(0, reinterpret_cast<const uint8_t*>(check), 9), 0xCBF43926u);
  std::vector<uint8_t> bytes(768);
  for (size_t i = 0; i < bytes.size(); ++i) bytes[i] = uint8_t(i);
  EXPECT_EQ(crc32_update(0, bytes.data(), bytes.size()), 0xB0C0DF2Au);  // zlib.crc32(bytes(range(256)) * 3)
  for (size_t split = 0; split <= 40; ++split)
    for (size_t off = 0; off < 8; ++off) {
      uint32_t c = crc32_update(0, bytes.data() + off, split);
      c = crc32_update(c, bytes.data() + off + split, 700 - split);
      uint32_t bytewise = ~0u;
      for (size_t i = off; i < off + 700; ++i) {
        bytewise ^= bytes[i];
        for (int k = 0; k < 8; ++k) bytewise = (bytewise & 1) ? 0xEDB88320u ^ (bytewise >> 1) : bytewise >> 1;
      }
      EXPECT_EQ(c, ~bytewise) << split << " " << off;
    }
}

TEST(Stream, DecodesItself) {
  Fixture f;
  EXPECT_EQ(f.decode(f.stream), DMC_OK);
}

TEST(Stream, EveryTruncatedPrefixIsRejected) {
  Fixture f;
  for (size_t n = 0; n < f.stream.size(); ++n) {
    std::vector<uint8_t> prefix(f.stream.begin(), f.stream.begin() + long(n));
    dmc_result r = f.decode(prefix);
    ASSERT_NE(r, DMC_OK) << "prefix " << n;
  }
}

TEST(Stream, EveryBitFlipIsRejected) {
  Fixture f;
  for (size_t i = 0; i < f.stream.size(); ++i)
    for (int b = 0; b < 8; ++b) {
      std::vector<uint8_t> s = f.stream;
      s[i] ^= uint8_t(1 << b);
      ASSERT_NE(f.decode(s), DMC_OK) << "byte " << i << " bit " << b;
    }
}

TEST(Stream, ResealedGarbageNeverCrashes) {
  // With the checksum recomputed, damage reaches the section decoders.
  Fixture f;
  std::mt19937 rng(5);
  int rejected = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    std::vector<uint8_t> s = f.stream;
    int flips = 1 + int(rng() % 4);
    for (int k = 0; k < flips; ++k) s[kFixedHeaderBytes + rng() % (s.size() - kFixedHeaderBytes)] ^= uint8_t(1 + rng() % 255);
    seal_stream(s);
    if (f.decode(s) != DMC_OK) ++rejected;
  }
  EXPECT_GT(rejected, 2000);  // most damage is caught by structure checks
}

TEST(Stream, SpecificErrors) {
  Fixture f;
  std::vector<uint8_t> s = f.stream;
  s[0] = 'X';
  EXPECT_EQ(f.decode(s), DMC_ERR_BAD_MAGIC);
  s = f.stream;
  s[4] = kMajor + 1;
  EXPECT_EQ(f.decode(s), DMC_ERR_UNSUPPORTED_VERSION);
  s = f.stream;
  s.push_back(0);
  EXPECT_EQ(f.decode(s), DMC_ERR_TRAILING_DATA);
  s = f.stream;
  s[kCrcOffset] ^= 1;
  EXPECT_EQ(f.decode(s), DMC_ERR_CORRUPT);
  s = f.stream;
  s[6] = 1;  // reserved flags
  seal_stream(s);
  EXPECT_EQ(f.decode(s), DMC_ERR_CORRUPT);
  EXPECT_EQ(f.decode({}), DMC_ERR_INVALID_ARGUMENT);
}

TEST(Stream, WrongConnectivityIsReported) {
  Fixture f;
  MorphPrimitive other = f.mesh;
  std::swap(other.indices[0], other.indices[1]);
  std::vector<float> out(size_t(f.mesh.vertex_count) * f.mesh.target_count() * 3);
  dmc_decode_params p = {};
  p.indices = other.indices.data();
  p.index_count = other.indices.size();
  p.base_positions = f.mesh.base.data();
  p.targets = out.data();
  p.target_floats = out.size();
  EXPECT_EQ(dmc_decode(f.stream.data(), f.stream.size(), &p), DMC_ERR_CONNECTIVITY_MISMATCH);
  p.index_count -= 3;
  EXPECT_EQ(dmc_decode(f.stream.data(), f.stream.size(), &p), DMC_ERR_CONNECTIVITY_MISMATCH);
  p.indices = f.mesh.indices.data();
  p.index_count = f.mesh.indices.size();
  p.target_floats -= 1;
  EXPECT_EQ(dmc_decode(f.stream.data(), f.stream.size(), &p), DMC_ERR_BUFFER_TOO_SMALL);
}

TEST(Stream, CallerLimitsAreHonoured) {
  Fixture f;
  dmc_limits lim;
  dmc_default_limits(&lim);
  EXPECT_EQ(f.decode(f.stream, &lim), DMC_OK);
  dmc_limits l = lim;
  l.max_vertices = f.mesh.vertex_count - 1;
  EXPECT_EQ(f.decode(f.stream, &l), DMC_ERR_LIMIT);
  l = lim;
  l.max_targets = f.mesh.target_count() - 1;
  EXPECT_EQ(f.decode(f.stream, &l), DMC_ERR_LIMIT);
  l = lim;
  l.max_output_bytes = 100;
  EXPECT_EQ(f.decode(f.stream, &l), DMC_ERR_LIMIT);
  l = lim;
  l.max_basis_size = 0;
  EXPECT_EQ(f.decode(f.stream, &l), DMC_ERR_LIMIT);
  l = lim;
  l.max_work_per_byte = 1;
  EXPECT_EQ(f.decode(f.stream, &l), DMC_ERR_LIMIT);
}

// A 1 KB stream whose header claims the largest counts the limits allow:
// rejected up front by the count-versus-bytes checks, quickly.
TEST(Stream, HostileCountsAreRefusedBeforeAllocation) {
  std::mt19937 rng(11);
  auto t0 = std::chrono::steady_clock::now();
  for (int trial = 0; trial < 200; ++trial) {
    StreamHeader h;
    h.major = kMajor;
    h.strategy = uint8_t(rng() % 4);
    h.cost = 1;
    h.vertex_count = (1u << 24) >> (rng() % 8);
    h.triangle_count = (1u << 26) >> (rng() % 8);
    h.target_count = 1 + rng() % 4096;
    h.basis_size = std::min<uint32_t>(3 * h.target_count, 1 + rng() % 1024);
    uint32_t budget = 1000;
    for (uint32_t& sz : h.section_size) {
      sz = rng() % (budget + 1);
      budget -= sz;
    }
    std::vector<uint8_t> s;
    write_header(h, s);
    size_t body = 0;
    for (uint32_t sz : h.section_size) body += sz;
    for (size_t i = 0; i < body; ++i) s.push_back(uint8_t(rng()));
    seal_stream(s);
    dmc_info info;
    const char* detail = nullptr;
    dmc_result r = dmc_read_info(s.data(), s.size(), nullptr, &info, &detail);
    EXPECT_NE(r, DMC_OK) << "trial " << trial;
    // dmc_decode gets the same answer without touching memory for outputs.
    float dummy[3];
    dmc_decode_params p = {};
    uint32_t idx[3] = {0, 1, 2};
    p.indices = idx;
    p.index_count = 3;
    p.targets = dummy;
    p.target_floats = 3;
    EXPECT_NE(dmc_decode(s.data(), s.size(), &p), DMC_OK);
  }
  double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  RecordProperty("seconds", std::to_string(seconds));
}

TEST(Stream, ScratchBufferFromCaller) {
  Fixture f;
  dmc_info info;
  ASSERT_EQ(dmc_read_info(f.stream.data(), f.stream.size(), nullptr, &info, nullptr), DMC_OK);
  std::vector<uint64_t> scratch(info.scratch_bytes / 8 + 1);
  std::vector<float> out(info.output_floats);
  dmc_decode_params p = {};
  p.indices = f.mesh.indices.data();
  p.index_count = f.mesh.indices.size();
  p.base_positions = f.mesh.base.data();
  p.targets = out.data();
  p.target_floats = out.size();
  p.scratch = scratch.data();
  p.scratch_size = scratch.size() * 8;
  EXPECT_EQ(dmc_decode(f.stream.data(), f.stream.size(), &p), DMC_OK);
  p.scratch_size = info.scratch_bytes - 1;
  EXPECT_EQ(dmc_decode(f.stream.data(), f.stream.size(), &p), DMC_ERR_BUFFER_TOO_SMALL);
}

}  // namespace
}  // namespace dmc
