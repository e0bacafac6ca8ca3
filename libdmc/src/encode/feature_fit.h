// Feature vectors fitted to the decoded basis: the least-squares
// coefficients of each vertex's displacement trajectory on the decoded W
// after removing the decoded average, rounded to integers (units of Q).
// Fitting against what the decoder will have, rather than the exact PCA,
// absorbs part of the basis quantisation error.
#pragma once

#include <cstdint>
#include <vector>

#include "basis_coder.h"

namespace dmc {

// Returns V x N integer features, row-major; optionally also the real-valued
// optimum (V x N) and the Gram matrix W^T W (N x N) the rounding departs from.
std::vector<int32_t> fit_features(const float* disp, uint32_t vertex_count,
                                  uint32_t target_count, const CodedBasis& basis, int threads,
                                  std::vector<double>* real = nullptr,
                                  std::vector<double>* gram = nullptr);

}  // namespace dmc
