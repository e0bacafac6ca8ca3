// A quantised base under a frame sequence: the targets coded as given leave
// the base's offset in every frame, and the encoder must count it there.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "dmc/dmc_decode.h"
#include "test_meshes.h"

namespace dmc {
namespace {

// The base rounded to a grid of |step| (as Draco's quantisation would).
std::vector<float> rounded(const std::vector<float>& base, float step) {
  std::vector<float> out(base.size());
  for (size_t i = 0; i < base.size(); ++i) out[i] = step * std::round(base[i] / step);
  return out;
}

std::vector<float> decode(const std::vector<uint8_t>& s, const MorphPrimitive& m, const std::vector<float>& base) {
  std::vector<float> out(size_t(m.vertex_count) * m.target_count() * 3);
  dmc_decode_params p = {};
  p.indices = m.indices.data();
  p.index_count = m.indices.size();
  p.base_positions = base.data();
  p.targets = out.data();
  p.target_floats = out.size();
  EXPECT_EQ(dmc_decode(s.data(), s.size(), &p), DMC_OK);
  return out;
}

class BaseOffset : public ::testing::TestWithParam<bool> {};

// Loaders see decoded base + decoded target; its error against the source
// frames is what the error target bounds, and what the encoder reports.
TEST_P(BaseOffset, ErrorTargetHoldsOnTheDecodedFrames) {
  MorphPrimitive m = test::wave_grid(16, 30);
  m.decoded_base = rounded(m.base, 0.013f);
  m.keep_displacements = GetParam();
  EncodeOptions o;
  o.error_pct = 2.0;
  std::vector<uint8_t> s;
  EncodeStats st;
  ASSERT_TRUE(encode_morph(m, o, &s, &st).ok);
  std::vector<float> dec = decode(s, m, m.decoded_base);
  FrameError e = frame_error(m.vertex_count, m.target_count(), m.base.data(), m.targets.data(),
                             m.decoded_base.data(), dec.data());
  EXPECT_LE(e.kg_pct(), o.error_pct);
  EXPECT_NEAR(e.kg_pct(), st.kg_error_pct, 1e-9);
  // The offset is large enough to matter: without it in the frames the
  // error would be far smaller than what was measured.
  FrameError base_only = frame_error(m.vertex_count, m.target_count(), m.base.data(), m.targets.data(),
                                     m.decoded_base.data(), m.targets.data());
  EXPECT_GT(base_only.kg_pct(), 0.05 * o.error_pct);
}

INSTANTIATE_TEST_SUITE_P(Targets, BaseOffset, ::testing::Bool(),
                         [](const ::testing::TestParamInfo<bool>& i) {
                           return i.param ? std::string("AsGiven") : std::string("RelativeToDecodedBase");
                         });

// The plan's estimates for candidate base errors: more base error leaves
// the stream less room (more bits), and an error past the budget none.
TEST(BaseOffset, PlanPricesEachCandidateBaseError) {
  MorphPrimitive m = test::wave_grid(16, 30);
  EncodeOptions o;
  o.error_pct = 2.0;
  o.plan_only = true;
  FrameError energy = frame_error(m.vertex_count, m.target_count(), m.base.data(), m.targets.data(),
                                  m.base.data(), m.targets.data());
  const double budget = std::pow(o.error_pct / 100, 2) * energy.energy_sq / double(m.target_count() + 1);
  // Half the budget gone costs about half a bit per coded component; the
  // estimate resolves that, not smaller differences.
  o.plan_base_errors = {0.0, 0.5 * budget, 1.5 * budget};
  std::vector<uint8_t> none;
  EncodeStats st;
  ASSERT_TRUE(encode_morph(m, o, &none, &st).ok);
  ASSERT_EQ(st.plan_bits.size(), 3u);
  EXPECT_TRUE(std::isfinite(st.plan_bits[0]));
  EXPECT_GT(st.plan_bits[0], 0);
  EXPECT_GT(st.plan_bits[1], 1.05 * st.plan_bits[0]);
  EXPECT_EQ(st.plan_bits[2], std::numeric_limits<double>::infinity());
}

}  // namespace
}  // namespace dmc
