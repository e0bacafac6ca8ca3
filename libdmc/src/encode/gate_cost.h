// Costs of every potential gate (paper section 6): K_l, the sum of residual
// magnitudes (Eq. 4), or K_e, the bits those residuals need under one
// zero-mean Laplace model per PCA component fitted to the residuals of all
// potential gates (Eqs. 7 to 13).
#pragma once

#include <cstdint>
#include <vector>

#include "../common/mesh_adjacency.h"

namespace dmc {

// Indexed by gate code (slot * 2 + direction); +infinity where a code has no
// gate. |features| is V x N integer.
// |base| (V x 3) gives the geometric predictor's weights; null means the
// parallelogram rule.
std::vector<float> gate_costs(const Adjacency& adj, const int32_t* features, uint32_t basis_size,
                              uint8_t cost, const float* base);

// Laplace bit-cost coefficients of Eq. 12 for a residual scale b (in units of
// the quantisation step): D(0) = alpha, D(r) = beta + |r| gamma.
struct LaplaceCost {
  double alpha, beta, gamma;
};
LaplaceCost laplace_cost(double b);

}  // namespace dmc
