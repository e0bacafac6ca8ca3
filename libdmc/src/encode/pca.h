// Trajectory-space PCA (paper section 4) of displacement trajectories: each
// vertex's 3T displacements form a column; the average column is removed and
// the eigenvectors of the 3T x 3T autocorrelation S S^T, strongest first,
// span the trajectory subspace.
#pragma once

#include <Eigen/Dense>
#include <cstdint>
#include <vector>

namespace dmc {

struct Pca {
  uint32_t dim = 0;              // 3T
  std::vector<double> mean;      // 3T, the average trajectory A
  Eigen::MatrixXd vectors;       // 3T x R eigen-trajectories, descending
  std::vector<double> values;    // R eigenvalues = squared norm of each coefficient row
  double total_energy = 0;       // ||S||_F^2 = sum of all eigenvalues

  // Squared truncation error when keeping the first n components.
  double truncation_sq(uint32_t n) const;
};

// |disp| is T x V x 3 (glTF target layout), float or double. Without
// |centre| the average trajectory is zero and the components are those of
// the raw second moment: a vertex that does not move then has all-zero
// coefficients, and decodes to exact zeros.
template <typename Scalar>
Pca compute_pca(const Scalar* disp, uint32_t vertex_count, uint32_t target_count, int threads, bool centre = true);

// Coefficients C = S^T E of every vertex on the first n components (V x n,
// row-major), the feature vectors before quantisation.
template <typename Scalar>
std::vector<double> pca_coefficients(const Pca& pca, const Scalar* disp, uint32_t vertex_count,
                                     uint32_t n);

}  // namespace dmc
