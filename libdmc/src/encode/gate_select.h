// Encoder-side gate selection (paper sections 5 and 7): grow the processed
// region one triangle at a time, always taking first any open gate whose apex
// is already known, then
//   S1: the open gate of lowest cost,
//   S2: an open gate whose cost is the lowest any gate into its apex has
//       (K = K_min), else the lowest cost,
//   S3: the open gate of lowest K - K_min.
// The result says which gate predicts each vertex; the traversal then sends
// those choices as one flag per gate in decoder order.
#pragma once

#include <cstdint>
#include <vector>

#include "../common/mesh_adjacency.h"

namespace dmc {

// |cost| is indexed by gate code (see gate_costs). Returns, per vertex, the
// code of its predicting gate, or kNone for vertices reached without one.
std::vector<uint32_t> select_gates(const Adjacency& adj, const std::vector<float>& cost,
                                   uint8_t strategy);

}  // namespace dmc
