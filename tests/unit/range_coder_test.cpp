// Entropy coder round trips: adaptive bits, equiprobable bits, integers.
#include <gtest/gtest.h>

#include <random>

#include "common/int_coder.h"
#include "common/range_coder.h"
#include "common/temporal_coder.h"

namespace dmc {
namespace {

TEST(RangeCoder, AdaptiveBitsRoundTrip) {
  std::mt19937 rng(1);
  std::vector<int> bits(200000);
  for (size_t i = 0; i < bits.size(); ++i) bits[i] = (rng() % 100) < (i % 3 == 0 ? 3 : 60);
  std::vector<uint8_t> out;
  RangeEncoder enc(&out);
  BitModel m[3];
  for (size_t i = 0; i < bits.size(); ++i) enc.encode(m[i % 3], bits[i]);
  enc.finish();
  RangeDecoder dec(out.data(), out.size());
  BitModel d[3];
  for (size_t i = 0; i < bits.size(); ++i) ASSERT_EQ(dec.decode(d[i % 3]), bits[i]) << i;
  EXPECT_TRUE(dec.exhausted_exactly());
  // Skewed bits must cost well under one bit each.
  EXPECT_LT(out.size() * 8, bits.size());
}

TEST(RangeCoder, LongRunsOfCertainBits) {
  // Saturated models and carry propagation through 0xFF runs.
  std::vector<uint8_t> out;
  RangeEncoder enc(&out);
  BitModel m;
  const int n = 1 << 20;
  for (int i = 0; i < n; ++i) enc.encode(m, i == n / 2);
  enc.finish();
  RangeDecoder dec(out.data(), out.size());
  BitModel d;
  for (int i = 0; i < n; ++i) ASSERT_EQ(dec.decode(d), int(i == n / 2));
  EXPECT_TRUE(dec.exhausted_exactly());
  // The format's count check assumes at most ~2556 decisions per byte.
  EXPECT_GT(out.size() * 2600, size_t(n));
}

TEST(RangeCoder, DirectBitsAndIntegers) {
  std::mt19937 rng(7);
  std::vector<int32_t> values;
  for (int i = 0; i < 50000; ++i) {
    int e = int(rng() % 27);
    int32_t mag = int32_t(rng() & ((1u << e) - 1));
    values.push_back((rng() & 1) ? -mag : mag);
  }
  values.push_back((1 << 27) - 1);
  values.push_back(-((1 << 27) - 1));
  values.push_back(0);
  std::vector<uint8_t> out;
  RangeEncoder enc(&out);
  IntModel m[4];
  for (size_t i = 0; i < values.size(); ++i) {
    encode_int(enc, m[i % 4], values[i]);
    enc.encode_direct(uint32_t(i) & 0x1FFF, 13);
  }
  enc.finish();
  RangeDecoder dec(out.data(), out.size());
  IntModel d[4];
  for (size_t i = 0; i < values.size(); ++i) {
    ASSERT_EQ(decode_int(dec, d[i % 4]), values[i]) << i;
    ASSERT_EQ(dec.decode_direct(13), uint32_t(i) & 0x1FFF);
  }
  EXPECT_TRUE(dec.exhausted_exactly());
}

TEST(RangeCoder, TruncationAndPaddingAreDetected) {
  std::vector<uint8_t> out;
  RangeEncoder enc(&out);
  IntModel m;
  for (int i = 0; i < 1000; ++i) encode_int(enc, m, (i * 37) % 101 - 50);
  enc.finish();
  for (size_t cut : {size_t(0), size_t(1), out.size() / 2, out.size() - 1}) {
    RangeDecoder dec(out.data(), cut);
    IntModel d;
    for (int i = 0; i < 1000; ++i) decode_int(dec, d);
    EXPECT_FALSE(dec.exhausted_exactly()) << cut;
  }
  std::vector<uint8_t> padded = out;
  padded.push_back(0);
  RangeDecoder dec(padded.data(), padded.size());
  IntModel d;
  for (int i = 0; i < 1000; ++i) decode_int(dec, d);
  EXPECT_FALSE(dec.exhausted_exactly());
}

TEST(RangeCoder, BitCostMatchesEncodedSize) {
  std::mt19937 rng(3);
  std::vector<int32_t> values(20000);
  for (auto& v : values) v = int32_t(rng() % 21) - 10;
  std::vector<uint8_t> out;
  RangeEncoder enc(&out);
  BitCost cost;
  IntModel a, b;
  for (int32_t v : values) {
    encode_int(enc, a, v);
    encode_int(cost, b, v);
  }
  enc.finish();
  EXPECT_NEAR(cost.bits() / 8.0, double(out.size()), 0.01 * double(out.size()) + 8);
}

TEST(TemporalCoder, AllOrdersRoundTrip) {
  std::vector<int32_t> v(300);
  for (size_t i = 0; i < v.size(); ++i) v[i] = int32_t(1000 * std::sin(0.05 * double(i / 3)) + (i % 3) * 77);
  for (int order = 0; order <= 2; ++order) {
    std::vector<uint8_t> out;
    RangeEncoder enc(&out);
    TemporalModels m;
    ASSERT_TRUE(encode_temporal(enc, m, v.data(), uint32_t(v.size()), order));
    enc.finish();
    RangeDecoder dec(out.data(), out.size());
    TemporalModels d;
    std::vector<int32_t> back(v.size());
    ASSERT_TRUE(decode_temporal(dec, d, back.data(), uint32_t(back.size()), order));
    EXPECT_EQ(back, v);
    EXPECT_TRUE(dec.exhausted_exactly());
  }
}

}  // namespace
}  // namespace dmc
