#include "pca.h"

#include <algorithm>
#include <thread>

namespace dmc {

namespace {

constexpr uint32_t kBlock = 2048;

// Centred trajectories of vertices [v0, v0 + n) as columns.
template <typename Scalar>
Eigen::MatrixXd centred_block(const Scalar* disp, uint32_t V, uint32_t T,
                              const std::vector<double>& mean, uint32_t v0, uint32_t n) {
  Eigen::MatrixXd S(3 * T, n);
  for (uint32_t t = 0; t < T; ++t)
    for (uint32_t i = 0; i < n; ++i)
      for (uint32_t a = 0; a < 3; ++a)
        S(3 * t + a, i) = double(disp[(size_t(t) * V + v0 + i) * 3 + a]) - mean[3 * t + a];
  return S;
}

void sort_descending(const Eigen::VectorXd& values, const Eigen::MatrixXd& vectors, Pca* pca) {
  const Eigen::Index R = values.size();
  pca->values.resize(R);
  pca->vectors.resize(vectors.rows(), R);
  for (Eigen::Index i = 0; i < R; ++i) {
    Eigen::Index src = R - 1 - i;
    pca->values[i] = std::max(0.0, values(src));
    Eigen::VectorXd v = vectors.col(src);
    // Fix the sign so the result does not depend on the solver's whim.
    Eigen::Index arg;
    v.cwiseAbs().maxCoeff(&arg);
    if (v(arg) < 0) v = -v;
    pca->vectors.col(i) = v;
  }
}

}  // namespace

double Pca::truncation_sq(uint32_t n) const {
  double s = 0;
  for (size_t j = n; j < values.size(); ++j) s += values[j];
  return s;
}

template <typename Scalar>
Pca compute_pca(const Scalar* disp, uint32_t V, uint32_t T, int threads, bool centre) {
  Pca pca;
  const uint32_t D = 3 * T;
  pca.dim = D;
  pca.mean.assign(D, 0.0);
  if (centre) {
    for (uint32_t t = 0; t < T; ++t)
      for (uint32_t v = 0; v < V; ++v)
        for (uint32_t a = 0; a < 3; ++a) pca.mean[3 * t + a] += disp[(size_t(t) * V + v) * 3 + a];
    for (double& m : pca.mean) m /= std::max<uint32_t>(V, 1);
  }

  if (V < D) {
    // Few vertices: the V x V Gram matrix has the same non-zero spectrum.
    Eigen::MatrixXd S = centred_block(disp, V, T, pca.mean, 0, V);
    Eigen::MatrixXd G = S.transpose() * S;
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(G);
    Eigen::VectorXd lambda = es.eigenvalues();
    Eigen::MatrixXd U = S * es.eigenvectors();
    // Directions with (numerically) no energy are noise, not orthogonal to
    // the rest; they carry nothing, so they become zero vectors.
    double top = std::max(0.0, lambda.maxCoeff());
    for (Eigen::Index i = 0; i < U.cols(); ++i) {
      double norm = U.col(i).norm();
      if (lambda(i) > 1e-12 * top && norm > 0) U.col(i) /= norm;
      else U.col(i).setZero();
    }
    sort_descending(lambda, U, &pca);
  } else {
    int nt = std::max(1, std::min(threads, int((V + kBlock - 1) / kBlock)));
    std::vector<Eigen::MatrixXd> partial(nt, Eigen::MatrixXd::Zero(D, D));
    std::vector<std::thread> pool;
    for (int w = 0; w < nt; ++w) {
      pool.emplace_back([&, w] {
        for (uint32_t v0 = uint32_t(w) * kBlock; v0 < V; v0 += uint32_t(nt) * kBlock) {
          uint32_t n = std::min(kBlock, V - v0);
          Eigen::MatrixXd S = centred_block(disp, V, T, pca.mean, v0, n);
          partial[w].selfadjointView<Eigen::Lower>().rankUpdate(S);
        }
      });
    }
    for (auto& th : pool) th.join();
    Eigen::MatrixXd Q = partial[0];
    for (int w = 1; w < nt; ++w) Q += partial[w];
    Q = Q.selfadjointView<Eigen::Lower>();
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(Q);
    sort_descending(es.eigenvalues(), es.eigenvectors(), &pca);
  }
  pca.total_energy = 0;
  for (double l : pca.values) pca.total_energy += l;
  return pca;
}

template <typename Scalar>
std::vector<double> pca_coefficients(const Pca& pca, const Scalar* disp, uint32_t V, uint32_t n) {
  std::vector<double> C(size_t(V) * n);
  const uint32_t T = pca.dim / 3;
  Eigen::MatrixXd E = pca.vectors.leftCols(n);
  for (uint32_t v0 = 0; v0 < V; v0 += kBlock) {
    uint32_t b = std::min(kBlock, V - v0);
    Eigen::MatrixXd S = centred_block(disp, V, T, pca.mean, v0, b);
    Eigen::MatrixXd Cb = S.transpose() * E;  // b x n
    for (uint32_t i = 0; i < b; ++i)
      for (uint32_t j = 0; j < n; ++j) C[size_t(v0 + i) * n + j] = Cb(i, j);
  }
  return C;
}

template Pca compute_pca<float>(const float*, uint32_t, uint32_t, int, bool);
template Pca compute_pca<double>(const double*, uint32_t, uint32_t, int, bool);
template std::vector<double> pca_coefficients<float>(const Pca&, const float*, uint32_t, uint32_t);
template std::vector<double> pca_coefficients<double>(const Pca&, const double*, uint32_t, uint32_t);

}  // namespace dmc
