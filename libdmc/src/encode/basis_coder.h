// Quantises and codes the average trajectory and the N basis vectors
// (spec/bitstream.md, "Average" and "Basis"), and returns the values exactly
// as the decoder will rebuild them, so that features are fitted against the
// decoded basis.
#pragma once

#include <cstdint>
#include <vector>

#include "pca.h"

namespace dmc {

struct CodedBasis {
  uint32_t basis_size = 0;
  std::vector<float> average;  // 3T, decoded
  std::vector<float> basis;    // 3T x N row-major, decoded, scaled by Q
  std::vector<uint8_t> average_section;
  std::vector<uint8_t> basis_section;
};

// Steps: |average_step| in model units; |basis_steps|[j] for the orthonormal
// E_j. The stored basis is E_j * Q, so features come out in units of Q.
CodedBasis code_basis(const Pca& pca, uint32_t n, double q, double average_step,
                      const std::vector<double>& basis_steps);

}  // namespace dmc
