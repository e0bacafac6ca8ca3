#include "gate_cost.h"

#include <cmath>
#include <limits>

#include "../common/format.h"
#include "../common/traversal.h"

namespace dmc {

namespace {

template <typename F>
void for_each_gate(const Adjacency& adj, F&& f) {
  uint32_t slots = 3 * adj.triangle_count;
  for (uint32_t s = 0; s < slots; ++s)
    for (int dir = 0; dir < 2; ++dir) {
      uint32_t far = adj.neighbour(s, dir);
      if (far == kNone) continue;
      f(s * 2 + uint32_t(dir), adj.edge_a(s), adj.edge_b(s), adj.opposite(s), adj.opposite(far));
    }
}

}  // namespace

LaplaceCost laplace_cost(double b) {
  const double ln2 = std::log(2.0);
  b = std::max(b, 1e-3);
  double x = 1.0 / b;  // d / b with d = 1
  // log2(exp(x) - 1), stable for large x.
  double log_expm1 = x > 30 ? x / ln2 : std::log2(std::expm1(x));
  LaplaceCost c;
  c.alpha = -std::log2(-std::expm1(-x / 2));
  c.beta = x / (2 * ln2) - log_expm1 + 1;
  c.gamma = x / ln2;
  return c;
}

std::vector<float> gate_costs(const Adjacency& adj, const int32_t* C, uint32_t N, uint8_t cost) {
  std::vector<float> out(size_t(adj.triangle_count) * 6, std::numeric_limits<float>::infinity());
  auto residual = [&](uint32_t v1, uint32_t v2, uint32_t v3, uint32_t v4, uint32_t j) {
    const int32_t* a = C + size_t(v1) * N;
    const int32_t* b = C + size_t(v2) * N;
    const int32_t* c = C + size_t(v3) * N;
    const int32_t* d = C + size_t(v4) * N;
    return double(int64_t(d[j]) - (int64_t(a[j]) + b[j] - c[j]));
  };
  if (cost == kCostLength) {
    for_each_gate(adj, [&](uint32_t code, uint32_t v1, uint32_t v2, uint32_t v3, uint32_t v4) {
      double s = 0;
      for (uint32_t j = 0; j < N; ++j) s += std::fabs(residual(v1, v2, v3, v4, j));
      out[code] = float(s);
    });
    return out;
  }
  // Eqs. 7 to 9: per-component mean and variance over all potential gates.
  std::vector<double> sum(N, 0.0), sum_sq(N, 0.0);
  uint64_t count = 0;
  for_each_gate(adj, [&](uint32_t, uint32_t v1, uint32_t v2, uint32_t v3, uint32_t v4) {
    for (uint32_t j = 0; j < N; ++j) {
      double r = residual(v1, v2, v3, v4, j);
      sum[j] += r;
      sum_sq[j] += r * r;
    }
    ++count;
  });
  std::vector<LaplaceCost> model(N);
  for (uint32_t j = 0; j < N; ++j) {
    double mean = count ? sum[j] / double(count) : 0;
    double var = count > 1 ? (sum_sq[j] - double(count) * mean * mean) / double(count - 1) : 0;
    model[j] = laplace_cost(std::sqrt(std::max(var, 0.0) / 2));
  }
  for_each_gate(adj, [&](uint32_t code, uint32_t v1, uint32_t v2, uint32_t v3, uint32_t v4) {
    double s = 0;
    for (uint32_t j = 0; j < N; ++j) {
      double r = std::fabs(residual(v1, v2, v3, v4, j));
      s += r == 0 ? model[j].alpha : model[j].beta + r * model[j].gamma;
    }
    out[code] = float(s);
  });
  return out;
}

}  // namespace dmc
