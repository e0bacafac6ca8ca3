#include "feature_fit.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <thread>

#include "../common/format.h"

namespace dmc {

std::vector<int32_t> fit_features(const float* disp, uint32_t V, uint32_t T,
                                  const CodedBasis& basis, int threads, std::vector<double>* real,
                                  std::vector<double>* gram_out) {
  const uint32_t N = basis.basis_size, D = 3 * T;
  std::vector<int32_t> out(size_t(V) * N);
  if (N == 0 || V == 0) return out;
  Eigen::MatrixXd W(D, N);
  for (uint32_t r = 0; r < D; ++r)
    for (uint32_t j = 0; j < N; ++j) W(r, j) = basis.basis[size_t(r) * N + j];
  Eigen::MatrixXd G = W.transpose() * W;
  // Components whose quantised basis vector is all zeros carry nothing; a
  // tiny ridge keeps the system solvable and gives them zero coefficients.
  Eigen::MatrixXd Gr = G;
  double ridge = 1e-12 * std::max(G.diagonal().maxCoeff(), 1e-300);
  for (uint32_t j = 0; j < N; ++j) Gr(j, j) += ridge;
  Eigen::LDLT<Eigen::MatrixXd> gram(Gr);
  Eigen::MatrixXd Wt = W.transpose();
  if (gram_out) {
    gram_out->resize(size_t(N) * N);
    for (uint32_t i = 0; i < N; ++i)
      for (uint32_t j = 0; j < N; ++j) (*gram_out)[size_t(i) * N + j] = G(i, j);
  }
  if (real) real->resize(size_t(V) * N);

  const uint32_t block = 1024;
  int nt = std::max(1, std::min(threads, int((V + block - 1) / block)));
  std::vector<std::thread> pool;
  for (int w = 0; w < nt; ++w) {
    pool.emplace_back([&, w] {
      Eigen::MatrixXd X(D, block);
      for (uint32_t v0 = uint32_t(w) * block; v0 < V; v0 += uint32_t(nt) * block) {
        uint32_t b = std::min(block, V - v0);
        for (uint32_t t = 0; t < T; ++t)
          for (uint32_t i = 0; i < b; ++i)
            for (uint32_t a = 0; a < 3; ++a)
              X(3 * t + a, i) =
                  double(disp[(size_t(t) * V + v0 + i) * 3 + a]) - double(basis.average[3 * t + a]);
        Eigen::MatrixXd C = gram.solve(Wt * X.leftCols(b));  // N x b
        const double cap = double(kMaxCodedMagnitude);
        for (uint32_t i = 0; i < b; ++i)
          for (uint32_t j = 0; j < N; ++j) {
            out[size_t(v0 + i) * N + j] = int32_t(std::max(-cap, std::min(cap, std::nearbyint(C(j, i)))));
            if (real) (*real)[size_t(v0 + i) * N + j] = C(j, i);
          }
      }
    });
  }
  for (auto& th : pool) th.join();
  return out;
}

}  // namespace dmc
