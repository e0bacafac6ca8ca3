// Rebuilds morph-target displacements from the decoded PCA representation:
// target t of vertex v, axis a = average[3t+a] + sum_j C[v][j] * W[3t+a][j].
//
// Every output element is summed in the same order (j ascending, separate
// multiply and add in float32) however the loops are vectorised, so the
// result is bit-identical on every platform built with -ffp-contract=off.
#pragma once

#include <cstdint>

namespace dmc {

// Features in blocks of kFeatureBlock vertices: block b holds, for each
// component j, the features of vertices 16b .. 16b + 15 contiguously (the
// kernel's sixteen lanes), zero past the last vertex. packed_features_floats
// is the size such a buffer needs.
constexpr uint32_t kFeatureBlock = 16;
inline uint64_t packed_features_floats(uint32_t vertex_count, uint32_t basis_size) {
  return (uint64_t(vertex_count) + kFeatureBlock - 1) / kFeatureBlock * kFeatureBlock * basis_size;
}
// features: V x N, vertex-major integers, into the blocked float layout.
void pack_features(uint32_t vertex_count, uint32_t basis_size, const int32_t* features, float* packed);

// packed: as pack_features writes it. basis: 3T x N row-major. average: 3T.
// out: T x V x 3 (target-major).
void reconstruct_targets(uint32_t vertex_count, uint32_t target_count, uint32_t basis_size, const float* packed,
                         const float* basis, const float* average, float* out);

}  // namespace dmc
