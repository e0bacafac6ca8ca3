// Predictions of feature vectors, identical in encoder and decoder
// (spec/bitstream.md, "Prediction").
#pragma once

#include <cmath>
#include <cstdint>

namespace dmc {

inline int64_t floor_div(int64_t x, int64_t d) {
  int64_t q = x / d;
  return (x % d != 0 && ((x < 0) != (d < 0))) ? q - 1 : q;
}
inline int64_t floor_half(int64_t x) { return floor_div(x, 2); }

// A vertex reached without a gate is predicted from the vertices of its
// triangle that are already known: none gives the reference row (or 0), one
// gives its value, two their floored mean.
inline int64_t seed_prediction(const int32_t* const* known_rows, int n, uint32_t j) {
  if (n == 0) return 0;
  if (n == 1) return known_rows[0][j];
  return floor_half(int64_t(known_rows[0][j]) + known_rows[1][j]);
}

// Gate prediction c4 = c3 + (wa (c1 - c3) + wb (c2 - c3)) / 64, rounded half
// up. wa = wb = 64 is the parallelogram rule (paper Eq. 3).
constexpr int32_t kWeightOne = 64;
constexpr int32_t kWeightMin = -2 * kWeightOne, kWeightMax = 3 * kWeightOne;

struct GateWeights {
  int32_t a = kWeightOne, b = kWeightOne;
};

inline int64_t gate_prediction(const int32_t* c1, const int32_t* c2, const int32_t* c3, uint32_t j,
                               GateWeights w) {
  if (w.a == kWeightOne && w.b == kWeightOne) return int64_t(c1[j]) + c2[j] - c3[j];
  int64_t d = int64_t(w.a) * (int64_t(c1[j]) - c3[j]) + int64_t(w.b) * (int64_t(c2[j]) - c3[j]);
  // floor((d + 32) / 64): an arithmetic shift (as GCC, Clang and MSVC
  // shift signed values, and C++20 requires).
  return int64_t(c3[j]) + ((d + kWeightOne / 2) >> 6);
}

// Geometry-guided weights: x4 - x3 written in the plane of the processed
// triangle as a (x1 - x3) + b (x2 - x3) by least squares on the base
// positions, so the prediction is exact wherever the features vary affinely
// over the surface (a rigid part, a smooth deformation), whatever the shape
// of the gate's quadrilateral. Every operation is a plain IEEE double
// operation in a fixed order, so all platforms agree.
inline GateWeights geometric_weights(const float* x1, const float* x2, const float* x3,
                                     const float* x4) {
  double e1[3], e2[3], d[3];
  for (int k = 0; k < 3; ++k) {
    e1[k] = double(x1[k]) - double(x3[k]);
    e2[k] = double(x2[k]) - double(x3[k]);
    d[k] = double(x4[k]) - double(x3[k]);
  }
  double g11 = e1[0] * e1[0] + e1[1] * e1[1] + e1[2] * e1[2];
  double g12 = e1[0] * e2[0] + e1[1] * e2[1] + e1[2] * e2[2];
  double g22 = e2[0] * e2[0] + e2[1] * e2[1] + e2[2] * e2[2];
  double b1 = e1[0] * d[0] + e1[1] * d[1] + e1[2] * d[2];
  double b2 = e2[0] * d[0] + e2[1] * d[1] + e2[2] * d[2];
  double det = g11 * g22 - g12 * g12;
  GateWeights w;
  // Sliver or degenerate triangles fall back to the parallelogram.
  if (!(det > 1e-6 * g11 * g22)) return w;
  double a = (b1 * g22 - b2 * g12) / det;
  double b = (b2 * g11 - b1 * g12) / det;
  double qa = std::floor(a * kWeightOne + 0.5), qb = std::floor(b * kWeightOne + 0.5);
  if (!(qa >= kWeightMin)) qa = kWeightMin;
  if (!(qa <= kWeightMax)) qa = kWeightMax;
  if (!(qb >= kWeightMin)) qb = kWeightMin;
  if (!(qb <= kWeightMax)) qb = kWeightMax;
  w.a = int32_t(qa);
  w.b = int32_t(qb);
  return w;
}

}  // namespace dmc
