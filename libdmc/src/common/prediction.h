// Predictions of feature vectors, identical in encoder and decoder.
#pragma once

#include <cstdint>

namespace dmc {

inline int64_t floor_half(int64_t x) { return x >= 0 ? x / 2 : -((-x + 1) / 2); }

// A vertex reached without a gate (the first vertices of a component, or an
// isolated vertex) is predicted from the vertices of its triangle that are
// already known: none gives 0, one gives its value, two their floored mean.
inline int64_t seed_prediction(const int32_t* const* known_rows, int n, uint32_t j) {
  if (n == 0) return 0;
  if (n == 1) return known_rows[0][j];
  return floor_half(int64_t(known_rows[0][j]) + known_rows[1][j]);
}

// Parallelogram rule (paper Eq. 3) on quantised feature vectors.
inline int64_t parallelogram(const int32_t* a, const int32_t* b, const int32_t* c, uint32_t j) {
  return int64_t(a[j]) + b[j] - c[j];
}

}  // namespace dmc
