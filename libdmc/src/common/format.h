// Constants of the dmc bitstream (spec/bitstream.md). Shared by encoder and
// decoder so that both sides agree on every number.
#pragma once

#include <cstdint>

namespace dmc {

constexpr uint8_t kMagic[4] = {'D', 'M', 'C', 'F'};
// The version the encoder writes; the decoder also reads every 1.x stream.
constexpr uint8_t kMajor = 2;
constexpr uint8_t kMinor = 0;
constexpr uint8_t kMajorV1 = 1;

// Fixed header: magic(4) major(1) minor(1) flags(1) strategy(1) cost(1)
// predictor(1) quant_bits_q8(i16) connectivity_hash(u32) base_hash(u32)
// crc32(u32), then varints.
constexpr uint32_t kFixedHeaderBytes = 24;
constexpr uint32_t kCrcOffset = 20;

enum Strategy : uint8_t { kS0 = 0, kS1 = 1, kS2 = 2, kS3 = 3 };
enum Cost : uint8_t { kCostLength = 0, kCostEntropy = 1 };
enum Predictor : uint8_t { kPredParallelogram = 0, kPredGeometric = 1 };

// Values decoded into feature vectors, basis and average are integers whose
// magnitude must stay exactly representable in float32.
constexpr int64_t kMaxCodedMagnitude = int64_t(1) << 24;

// Exp-Golomb prefix length cap: magnitudes up to 2^kMaxExpBits - 1.
constexpr int kMaxExpBits = 26;

// The adaptive binary models never give a decision a probability above
// 32697/32768, so one byte of coded data holds at most ~2556 decisions.
// Counts are checked against this before anything is allocated.
constexpr uint64_t kMaxDecisionsPerByte = 4096;
constexpr uint64_t kCoderSlackBytes = 8;

// Bitstream 2.x: no rANS symbol is coded with a probability above
// 32753/32768 (section 4.2), so a byte carries at most ~12,100 symbols; and
// N is at most 65535 so that a vertex's component count fits its escape.
constexpr uint64_t kMaxSymbolsPerByte = 16384;
constexpr uint32_t kMaxBasisV2 = 65535;

// Predictor orders for average and basis channels.
constexpr uint8_t kMaxTemporalOrder = 2;

}  // namespace dmc
