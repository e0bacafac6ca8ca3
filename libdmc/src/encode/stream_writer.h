// Assembles a complete stream: runs the shared decoder-order traversal with
// an encoding visitor, so flags and residuals are written in exactly the
// order the decoder will read them.
#pragma once

#include <cstdint>
#include <vector>

#include "../common/mesh_adjacency.h"
#include "../common/stream_header.h"
#include "basis_coder.h"

namespace dmc {

struct StreamPlan {
  StreamHeader header;  // counts, strategy, cost, k, hash; sizes are filled in
  const Adjacency* adjacency = nullptr;
  const int32_t* features = nullptr;  // V x N
  const uint32_t* chosen = nullptr;   // per vertex, for S1..S3
  const float* base = nullptr;        // V x 3 decoded base, for the geometric predictor
  // Rate-distortion optimised quantisation: with the least-squares optimum
  // |real| (V x N, units of Q) and the Gram matrix |gram| (N x N) of the
  // decoded basis, a residual moves one step toward zero when the bits it
  // saves are worth more than |lambda| times the error it adds.
  const double* real = nullptr;
  const double* gram = nullptr;
  double lambda = 0;
  const CodedBasis* basis = nullptr;
};

std::vector<uint8_t> write_stream(StreamPlan plan);

// Ideal code length in bits of the flags and residuals |plan| would write
// (flags alone in |flag_bits|), without producing bytes.
double estimate_feature_bits(const StreamPlan& plan, double* flag_bits);

}  // namespace dmc
