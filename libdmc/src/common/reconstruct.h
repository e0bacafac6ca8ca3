// Rebuilds morph-target displacements from the decoded PCA representation:
// target t of vertex v, axis a = average[3t+a] + sum_j C[v][j] * W[3t+a][j].
//
// Every output element is summed in the same order (j ascending, separate
// multiply and add in float32) however the loops are vectorised, so the
// result is bit-identical on every platform built with -ffp-contract=off.
#pragma once

#include <cstdint>

namespace dmc {

// features_t: N x V (component-major, so vertices are contiguous).
// basis: 3T x N row-major. average: 3T. out: T x V x 3 (target-major).
void reconstruct_targets(uint32_t vertex_count, uint32_t target_count, uint32_t basis_size,
                         const float* features_t, const float* basis, const float* average, float* out);

}  // namespace dmc
