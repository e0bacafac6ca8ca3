// The standard datasets in ../shared/data, where present: rate control meets
// the paper's error levels and the optimised traversal saves bits.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "gltf/accessor.h"
#include "gltf/compare.h"
#include "gltf/encode_file.h"
#include "gltf/document.h"
#include "gltf/morph_file.h"
#include "test_meshes.h"

namespace dmc {
namespace {

bool load(const std::string& name, MorphPrimitive* m) {
  std::string path = std::string(DMC_SHARED_DATA_DIR) + "/" + name + ".glb";
  if (!test::file_exists(path)) return false;
  gltf::Document doc;
  EXPECT_TRUE(gltf::load_document(path, &doc).ok);
  std::vector<gltf::MorphFrames> frames;
  EXPECT_TRUE(gltf::extract_frames(doc, &frames).ok);
  m->vertex_count = frames[0].vertex_count;
  m->base = frames[0].base;
  m->targets = frames[0].targets;
  EXPECT_TRUE(gltf::primitive_triangles(doc, doc.json["meshes"][0]["primitives"][0], m->vertex_count, &m->indices).ok);
  return true;
}

std::vector<float> decode(const std::vector<uint8_t>& s, const MorphPrimitive& m) {
  std::vector<float> out(size_t(m.vertex_count) * m.target_count() * 3);
  dmc_decode_params p = {};
  p.indices = m.indices.data();
  p.index_count = m.indices.size();
  p.base_positions = m.base.data();
  p.targets = out.data();
  p.target_floats = out.size();
  EXPECT_EQ(dmc_decode(s.data(), s.size(), &p), DMC_OK);
  return out;
}

class Dataset : public ::testing::TestWithParam<std::tuple<std::string, double, double>> {};

// Middle error level of the paper's Table 1; gain = 0.7 x residuals_gain_pct of Table 2.
TEST_P(Dataset, ErrorTargetAndTraversalGain) {
  auto [name, error, min_gain_pct] = GetParam();
  MorphPrimitive m;
  if (!load(name, &m)) GTEST_SKIP() << "../shared/data/" << name << ".glb not present; skipping";
  EncodeOptions o;
  o.error_pct = error;
  std::vector<uint8_t> s2;
  EncodeStats st2;
  ASSERT_TRUE(encode_morph(m, o, &s2, &st2).ok);
  double kg = frame_error(m.vertex_count, m.target_count(), m.base.data(), m.targets.data(), m.base.data(),
                          decode(s2, m).data())
                  .kg_pct();
  EXPECT_LE(kg, error);
  EXPECT_NEAR(kg, st2.kg_error_pct, 1e-9);

  EncodeOptions fixed;
  fixed.mode = RateMode::kFixed;
  fixed.basis_size = st2.basis_size;
  fixed.quant_bits = st2.quant_bits;
  fixed.strategy = 0;
  std::vector<uint8_t> s0;
  EncodeStats st0;
  ASSERT_TRUE(encode_morph(m, fixed, &s0, &st0).ok);
  auto features = [](const EncodeStats& s) {
    return double(s.section_bytes[DMC_SECTION_FLAGS] + s.section_bytes[DMC_SECTION_RESIDUALS]);
  };
  double gain = 100.0 * (1.0 - features(st2) / features(st0));
  EXPECT_GE(gain, min_gain_pct) << name;
  RecordProperty("gain_pct", std::to_string(gain));
}

INSTANTIATE_TEST_SUITE_P(Paper, Dataset,
                         ::testing::Values(std::make_tuple(std::string("horse-gallop"), 0.138, 0.7 * 22.2),
                                           std::make_tuple(std::string("dance"), 0.008, 0.7 * 14.8),
                                           std::make_tuple(std::string("cow"), 0.068, 0.7 * 17.0),
                                           std::make_tuple(std::string("chicken"), 0.017, 0.7 * 11.3)),
                         [](const ::testing::TestParamInfo<std::tuple<std::string, double, double>>& i) {
                           std::string n = std::get<0>(i.param) + "_" +
                                           std::to_string(int(std::lround(std::get<1>(i.param) * 1000)));
                           for (char& c : n)
                             if (c == '-') c = '_';
                           return n;
                         });

// The paper's finest dance level needs k near 10 bits: the cap that keeps
// features in the coded range must follow the real coefficients, not the
// loose bound sqrt(lambda_0).
TEST(Dataset, FinestPaperLevelReached) {
  MorphPrimitive m;
  if (!load("dance", &m)) GTEST_SKIP() << "../shared/data/dance.glb not present; skipping";
  EncodeOptions o;
  o.error_pct = 0.001;
  std::vector<uint8_t> s;
  EncodeStats st;
  Status r = encode_morph(m, o, &s, &st);
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_LE(frame_error(m.vertex_count, m.target_count(), m.base.data(), m.targets.data(), m.base.data(),
                        decode(s, m).data())
                .kg_pct(),
            0.001);
}

// Real-world files at the default target, Draco base: each primitive's own
// base error must leave room that the plan (made on the raw base) did not
// know about, including primitives whose motion is tiny beside the base.
class RealWorld : public ::testing::TestWithParam<const char*> {};

TEST_P(RealWorld, DefaultTargetMetPerPrimitive) {
  std::string path = std::string(DMC_SHARED_DATA_DIR) + "/realworld/" + GetParam();
  if (!test::file_exists(path)) GTEST_SKIP() << path << " not present; skipping";
  gltf::Document doc, orig;
  ASSERT_TRUE(gltf::load_document(path, &doc).ok);
  ASSERT_TRUE(gltf::load_document(path, &orig).ok);
  gltf::FileOptions o;
  gltf::EncodeReport report;
  Status st = gltf::encode_document(&doc, o, &report);
  ASSERT_TRUE(st.ok) << st.message;
  ASSERT_FALSE(report.primitives.empty());
  std::vector<const gltf::PrimitiveReport*> morph;
  for (const auto& p : report.primitives)
    if (!p.target_extent.empty()) morph.push_back(&p);
  for (const auto* p : morph) {
    if (p->kind == gltf::MorphKind::kFrameSequence) {
      EXPECT_LE(p->stats.kg_error_pct, o.codec.error_pct);
      continue;
    }
    // Blendshapes: every target within its own bound, 1 % of its motion.
    ASSERT_EQ(p->target_bound.size(), p->target_extent.size());
    for (size_t t = 0; t < p->target_bound.size(); ++t) {
      EXPECT_LE(p->displacement_error[t], p->target_bound[t]) << GetParam() << " target " << t;
      EXPECT_LE(p->target_bound[t], std::max(0.01 * p->target_extent[t], 1e-5)) << GetParam() << " target " << t;
    }
  }
  ASSERT_TRUE(gltf::decode_document(&doc).ok);
  std::vector<gltf::MorphFrames> fo, fd;
  ASSERT_TRUE(gltf::extract_frames(orig, &fo).ok);
  ASSERT_TRUE(gltf::extract_frames(doc, &fd).ok);
  ASSERT_EQ(fo.size(), fd.size());
  ASSERT_EQ(fo.size(), morph.size());
  for (size_t i = 0; i < fo.size(); ++i) {
    gltf::Comparison c;
    ASSERT_TRUE(gltf::compare_frames({fo[i]}, {fd[i]}, &c).ok);
    if (morph[i]->kind == gltf::MorphKind::kFrameSequence) {
      EXPECT_LE(c.error.kg_pct(), o.codec.error_pct * 1.001) << GetParam() << " primitive " << i;
      continue;
    }
    // The same bound, measured independently on the decoded file.
    ASSERT_EQ(c.per_primitive.size(), 1u);
    ASSERT_EQ(c.per_primitive[0].targets.size(), morph[i]->target_bound.size());
    for (size_t t = 0; t < morph[i]->target_bound.size(); ++t)
      EXPECT_LE(c.per_primitive[0].targets[t].max, morph[i]->target_bound[t] * 1.001)
          << GetParam() << " primitive " << i << " target " << t;
  }
}

INSTANTIATE_TEST_SUITE_P(Files, RealWorld,
                         ::testing::Values("robot-expressive.glb", "horse.glb", "flamingo.glb", "parrot.glb",
                                           "avatar-visemes.glb", "MorphStressTest/MorphStressTest.gltf",
                                           "AnimatedMorphCube/AnimatedMorphCube.gltf"),
                         [](const auto& info) {
                           std::string s = info.param;
                           s = s.substr(s.find_last_of('/') + 1);
                           s = s.substr(0, s.find_last_of('.'));
                           for (char& ch : s)
                             if (ch == '-') ch = '_';
                           return s;
                         });

}  // namespace
}  // namespace dmc
