// Encode/decode round trips: requested error met (checked independently of
// the encoder's own figure), every strategy and cost decodes, determinism.
#include <gtest/gtest.h>

#include <cctype>
#include <string>

#include <cmath>
#include <cstring>

#include "dmc/dmc_decode.h"
#include "dmc/dmc_encode.h"
#include "gltf/accessor.h"
#include "gltf/document.h"
#include "gltf/morph_file.h"
#include "test_meshes.h"

namespace dmc {
namespace {

MorphPrimitive load_sample(const std::string& name) {
  gltf::Document doc;
  Status st = gltf::load_document(std::string(DMC_SAMPLES_DIR) + "/" + name, &doc);
  EXPECT_TRUE(st.ok) << st.message;
  std::vector<gltf::MorphFrames> frames;
  st = gltf::extract_frames(doc, &frames);
  EXPECT_TRUE(st.ok) << st.message;
  MorphPrimitive m;
  if (frames.empty()) return m;
  m.vertex_count = frames[0].vertex_count;
  m.base = frames[0].base;
  m.targets = frames[0].targets;
  const gltf::Json& prim = doc.json["meshes"][0]["primitives"][0];
  EXPECT_TRUE(gltf::primitive_triangles(doc, prim, m.vertex_count, &m.indices).ok);
  return m;
}

std::vector<float> decode(const std::vector<uint8_t>& stream, const MorphPrimitive& m) {
  dmc_info info;
  EXPECT_EQ(dmc_read_info(stream.data(), stream.size(), nullptr, &info, nullptr), DMC_OK);
  std::vector<float> out(info.output_floats);
  dmc_decode_params p = {};
  p.indices = m.indices.data();
  p.index_count = m.indices.size();
  p.base_positions = m.base.data();
  p.targets = out.data();
  p.target_floats = out.size();
  dmc_result r = dmc_decode(stream.data(), stream.size(), &p);
  EXPECT_EQ(r, DMC_OK) << (p.error_detail ? p.error_detail : "");
  return out;
}

double independent_kg(const MorphPrimitive& m, const std::vector<float>& decoded) {
  return frame_error(m.vertex_count, m.target_count(), m.base.data(), m.targets.data(), m.base.data(),
                     decoded.data())
      .kg_pct();
}

class SampleRoundTrip : public ::testing::TestWithParam<std::tuple<std::string, double>> {};

TEST_P(SampleRoundTrip, MeetsRequestedError) {
  auto [name, target] = GetParam();
  MorphPrimitive m = load_sample(name);
  ASSERT_GT(m.vertex_count, 0u);
  EncodeOptions o;
  o.error_pct = target;
  std::vector<uint8_t> stream;
  EncodeStats stats;
  Status st = encode_morph(m, o, &stream, &stats);
  ASSERT_TRUE(st.ok) << st.message;
  std::vector<float> dec = decode(stream, m);
  double kg = independent_kg(m, dec);
  EXPECT_LE(kg, target);
  EXPECT_NEAR(kg, stats.kg_error_pct, 1e-6 * target);
  EXPECT_GT(kg, 0.5 * target);  // rate control spends its budget
  EXPECT_EQ(stats.stream_bytes, stream.size());
}

INSTANTIATE_TEST_SUITE_P(Samples, SampleRoundTrip,
                         ::testing::Combine(::testing::Values(std::string("wave-sheet.glb"),
                                                              std::string("bending-tube.glb"),
                                                              std::string("blob-moon.glb")),
                                            ::testing::Values(0.5, 0.05, 0.005)),
                         [](const ::testing::TestParamInfo<std::tuple<std::string, double>>& i) {
                           std::string n = std::get<0>(i.param).substr(0, std::get<0>(i.param).find('.')) + "_at_" +
                                           std::to_string(std::get<1>(i.param));
                           for (char& c : n)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           while (n.back() == '0') n.pop_back();
                           return n;
                         });

TEST(Codec, EveryStrategyAndCostDecodes) {
  MorphPrimitive m = load_sample("blob-moon.glb");
  for (uint8_t s = 0; s <= 3; ++s)
    for (uint8_t c = 0; c <= 1; ++c) {
      EncodeOptions o;
      o.mode = RateMode::kFixed;
      o.basis_size = 8;
      o.quant_bits = 5;
      o.strategy = s;
      o.cost = c;
      std::vector<uint8_t> stream;
      EncodeStats stats;
      ASSERT_TRUE(encode_morph(m, o, &stream, &stats).ok);
      dmc_info info;
      ASSERT_EQ(dmc_read_info(stream.data(), stream.size(), nullptr, &info, nullptr), DMC_OK);
      EXPECT_EQ(info.strategy, s);
      EXPECT_EQ(info.cost, c);
      EXPECT_EQ(info.basis_size, 8u);
      EXPECT_FLOAT_EQ(info.quant_bits, 5.0f);
      EXPECT_EQ(info.section_bytes[DMC_SECTION_FLAGS] == 0, s == 0);
      std::vector<float> dec = decode(stream, m);
      EXPECT_NEAR(independent_kg(m, dec), stats.kg_error_pct, 1e-9);
    }
}

TEST(Codec, OptimisedTraversalBeatsFixedOne) {
  MorphPrimitive m = load_sample("bending-tube.glb");
  auto feature_bytes = [&](uint8_t strategy) {
    EncodeOptions o;
    o.mode = RateMode::kFixed;
    o.basis_size = 10;
    o.quant_bits = 6;
    o.strategy = strategy;
    std::vector<uint8_t> stream;
    EncodeStats stats;
    EXPECT_TRUE(encode_morph(m, o, &stream, &stats).ok);
    return stats.section_bytes[DMC_SECTION_FLAGS] + stats.section_bytes[DMC_SECTION_RESIDUALS];
  };
  EXPECT_LT(feature_bytes(2), feature_bytes(0));
}

TEST(Codec, DeterministicEncodeAndDecode) {
  MorphPrimitive m = load_sample("wave-sheet.glb");
  EncodeOptions o;
  o.error_pct = 0.02;
  std::vector<uint8_t> a, b;
  ASSERT_TRUE(encode_morph(m, o, &a, nullptr).ok);
  o.threads = 1;
  ASSERT_TRUE(encode_morph(m, o, &b, nullptr).ok);
  EXPECT_EQ(a, b);  // thread count does not change the bytes
  std::vector<float> d1 = decode(a, m), d2 = decode(a, m);
  ASSERT_EQ(d1.size(), d2.size());
  EXPECT_EQ(std::memcmp(d1.data(), d2.data(), d1.size() * 4), 0);
}

TEST(Codec, MoreBitsMeansLessError) {
  MorphPrimitive m = test::wave_grid(16, 24);
  double last = 1e9;
  for (double k : {2.0, 4.0, 6.0, 8.0}) {
    EncodeOptions o;
    o.mode = RateMode::kFixed;
    o.basis_size = 12;
    o.quant_bits = k;
    EncodeStats stats;
    std::vector<uint8_t> stream;
    ASSERT_TRUE(encode_morph(m, o, &stream, &stats).ok);
    EXPECT_LT(stats.kg_error_pct, last);
    last = stats.kg_error_pct;
  }
}

// A mesh far from the origin that travels far: fine steps must not push the
// average trajectory or the features out of their coded range.
TEST(Codec, FineStepsOnLargeMotion) {
  MorphPrimitive m = test::wave_grid(10, 30);
  for (size_t v = 0; v < m.vertex_count; ++v) m.base[3 * v] += 1000.0f;
  const uint32_t V = m.vertex_count, T = m.target_count();
  for (uint32_t t = 0; t < T; ++t)
    for (uint32_t v = 0; v < V; ++v) m.targets[(size_t(t) * V + v) * 3 + 2] += 25.0f * float(t) / float(T);
  double last = 1e9;
  for (double k : {6.0, 10.0, 14.0}) {
    EncodeOptions o;
    o.mode = RateMode::kFixed;
    o.basis_size = 12;
    o.quant_bits = k;
    EncodeStats stats;
    std::vector<uint8_t> stream;
    ASSERT_TRUE(encode_morph(m, o, &stream, &stats).ok);
    EXPECT_LT(stats.kg_error_pct, last) << "k=" << k;
    last = stats.kg_error_pct;
  }
  EXPECT_LT(last, 0.01);
  EncodeOptions o;
  o.error_pct = 0.001;
  std::vector<uint8_t> stream;
  EncodeStats stats;
  ASSERT_TRUE(encode_morph(m, o, &stream, &stats).ok);
  EXPECT_LE(stats.kg_error_pct, 0.001);
}

TEST(Codec, UnreachableTargetIsReportedClearly) {
  MorphPrimitive m = test::wave_grid(6, 8);
  // Noise no PCA of 6 components per vertex can follow, at a tiny target.
  for (size_t i = 0; i < m.targets.size(); ++i) m.targets[i] += 1e-3f * float((i * 2654435761u) % 1000) / 1000.0f;
  EncodeOptions o;
  o.error_pct = 1e-7;
  std::vector<uint8_t> stream;
  Status st = encode_morph(m, o, &stream, nullptr);
  if (!st.ok) {
    EXPECT_NE(st.message.find("error target"), std::string::npos) << st.message;
  }
}

TEST(Codec, RejectsBadInput) {
  MorphPrimitive m = test::wave_grid(4, 5);
  std::vector<uint8_t> s;
  MorphPrimitive bad = m;
  bad.targets[7] = std::nanf("");
  EXPECT_FALSE(encode_morph(bad, {}, &s, nullptr).ok);
  bad = m;
  bad.indices.push_back(999);
  bad.indices.push_back(0);
  bad.indices.push_back(1);
  EXPECT_FALSE(encode_morph(bad, {}, &s, nullptr).ok);
  bad = m;
  bad.targets.pop_back();
  EXPECT_FALSE(encode_morph(bad, {}, &s, nullptr).ok);
  EncodeOptions o;
  o.error_pct = -1;
  EXPECT_FALSE(encode_morph(m, o, &s, nullptr).ok);
}

}  // namespace
}  // namespace dmc

namespace dmc {
namespace {

// dmc_decode_features hands out the factors of dmc_decode's output: the
// documented sum over them in order gives the same bits, and short buffers
// are refused before anything is written.
TEST(Codec, FeaturesReconstructToDecodedTargets) {
  MorphPrimitive m = load_sample("bending-tube.glb");
  ASSERT_GT(m.vertex_count, 0u);
  EncodeOptions o;
  o.error_pct = 0.05;
  std::vector<uint8_t> stream;
  EncodeStats stats;
  ASSERT_TRUE(encode_morph(m, o, &stream, &stats).ok);
  std::vector<float> targets = decode(stream, m);
  dmc_info info;
  ASSERT_EQ(dmc_read_info(stream.data(), stream.size(), nullptr, &info, nullptr), DMC_OK);
  const size_t V = info.vertex_count, T3 = 3 * size_t(info.target_count), N = info.basis_size;
  ASSERT_GT(N, 0u);
  std::vector<float> c(V * N, -1.0f), w(T3 * N, -1.0f), a(T3, -1.0f);
  dmc_features f = {c.data(), c.size(), w.data(), w.size() - 1, a.data(), a.size()};
  dmc_decode_params p = {};
  p.indices = m.indices.data();
  p.index_count = m.indices.size();
  p.base_positions = m.base.data();
  EXPECT_EQ(dmc_decode_features(stream.data(), stream.size(), &p, &f), DMC_ERR_BUFFER_TOO_SMALL);
  EXPECT_EQ(c[0], -1.0f);
  EXPECT_EQ(dmc_decode_features(stream.data(), stream.size(), &p, nullptr), DMC_ERR_INVALID_ARGUMENT);
  f.basis_floats = w.size();
  ASSERT_EQ(dmc_decode_features(stream.data(), stream.size(), &p, &f), DMC_OK) << p.error_detail;
  size_t mismatches = 0;
  for (size_t t = 0; t < T3 / 3; ++t)
    for (size_t v = 0; v < V; ++v)
      for (size_t i = 0; i < 3; ++i) {
        const size_t r = 3 * t + i;
        float acc = a[r];
        for (size_t j = 0; j < N; ++j) acc = acc + c[v * N + j] * w[r * N + j];
        uint32_t x, y;
        std::memcpy(&x, &acc, 4);
        std::memcpy(&y, &targets[(t * V + v) * 3 + i], 4);
        mismatches += x != y;
      }
  EXPECT_EQ(mismatches, 0u);
  for (float x : c) EXPECT_EQ(x, std::floor(x));
}

}  // namespace
}  // namespace dmc
