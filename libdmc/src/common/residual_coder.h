// Context modelling of feature-vector residuals (spec/bitstream.md,
// "Residuals"). Each PCA component has its own adaptive models, split by two
// local measures of how hard the vertex is to predict: the magnitude of the
// previous component's residual at the same vertex (prediction failures are
// correlated across components), and the recent residual activity at the
// gate's three known vertices relative to the running mean (hard regions of
// a mesh are contiguous).
#pragma once

#include <cstdint>

#include "int_coder.h"

namespace dmc {

constexpr int kPrevBuckets = 3;
constexpr int kActivityBuckets = 3;
constexpr int kResidualContexts = kPrevBuckets * kActivityBuckets;
constexpr uint32_t kActivityCap = 1u << 20;

struct ResidualModels {
  IntModel* seed;  // basis_size models: vertices coded without a gate
  IntModel* gate;  // basis_size * kResidualContexts models
};

// A vertex with no known neighbour (a new component's first vertex, an
// isolated vertex) may name an already decoded reference vertex to be
// predicted from: one adaptive flag, then the index in reference_bits(V)
// equiprobable bits.
inline int reference_bits(uint32_t vertex_count) {
  int n = 0;
  while (n < 32 && (uint64_t(1) << n) < vertex_count) ++n;
  return n;
}

inline uint32_t magnitude(int32_t v) { return v < 0 ? uint32_t(-int64_t(v)) : uint32_t(v); }

inline int prev_bucket(int32_t previous) {
  uint32_t a = magnitude(previous);
  return a == 0 ? 0 : (a <= 2 ? 1 : 2);
}

// Running statistics of per-vertex activity (sum of |residual| over the
// components of a gate-predicted vertex, capped).
struct ActivityTracker {
  uint64_t total = 0;
  uint64_t count = 0;

  int bucket(uint32_t a1, uint32_t a2, uint32_t a3) const {
    if (count == 0) return 1;
    uint64_t s = uint64_t(a1) + a2 + a3;
    uint64_t m3 = 3 * (total / count);
    if (2 * s < m3) return 0;
    if (s <= 2 * m3) return 1;
    return 2;
  }
  void add(uint32_t activity) {
    total += activity;
    ++count;
  }
};

inline uint32_t activity_of(const int32_t* residuals, uint32_t n) {
  uint64_t s = 0;
  for (uint32_t j = 0; j < n; ++j) s += magnitude(residuals[j]);
  return s > kActivityCap ? kActivityCap : uint32_t(s);
}

inline IntModel& gate_model(const ResidualModels& m, uint32_t j, int32_t previous, int activity) {
  return m.gate[size_t(j) * kResidualContexts + size_t(prev_bucket(previous)) * kActivityBuckets +
                size_t(activity)];
}

}  // namespace dmc
