#include "gate_cost.h"

#include <cmath>
#include <limits>

#include "../common/format.h"
#include "../common/prediction.h"
#include "../common/traversal.h"

namespace dmc {

namespace {

struct PotentialGate {
  uint32_t code, v1, v2, v3, v4;
  GateWeights w;
};

std::vector<PotentialGate> potential_gates(const Adjacency& adj, const float* base) {
  std::vector<PotentialGate> out;
  uint32_t slots = 3 * adj.triangle_count;
  out.reserve(slots);
  for (uint32_t s = 0; s < slots; ++s)
    for (int dir = 0; dir < 2; ++dir) {
      uint32_t far = adj.neighbour(s, dir);
      if (far == kNone) continue;
      PotentialGate g{s * 2 + uint32_t(dir), adj.edge_a(s), adj.edge_b(s), adj.opposite(s), adj.opposite(far), {}};
      if (base)
        g.w = geometric_weights(base + 3 * size_t(g.v1), base + 3 * size_t(g.v2), base + 3 * size_t(g.v3),
                                base + 3 * size_t(g.v4));
      out.push_back(g);
    }
  return out;
}

// K_e's Laplace scale is floored at this many quantisation steps. Below it
// the paper's model prices an isolated nonzero residual of a weak component
// at many more bits than the 2.x coder spends on it (its contexts see the
// neighbours' residuals), and the traversal then avoids gates that are in
// fact cheap. Mean codec-bytes ratio to the paper over its 12 points, floor
// 0 / 0.5 / 1 / 2 / 3 / 5: 0.870 / - / - / 0.867 / 0.866 / 0.867 (spec 14.1).
constexpr double kMinScale = 3.0;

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

std::vector<float> gate_costs(const Adjacency& adj, const int32_t* C, uint32_t N, uint8_t cost,
                              const float* base) {
  std::vector<float> out(size_t(adj.triangle_count) * 6, std::numeric_limits<float>::infinity());
  std::vector<PotentialGate> gates = potential_gates(adj, base);
  auto residual = [&](const PotentialGate& g, uint32_t j) {
    const int32_t* a = C + size_t(g.v1) * N;
    const int32_t* b = C + size_t(g.v2) * N;
    const int32_t* c = C + size_t(g.v3) * N;
    const int32_t* d = C + size_t(g.v4) * N;
    return double(int64_t(d[j]) - gate_prediction(a, b, c, j, g.w));
  };
  if (cost == kCostLength) {
    for (const PotentialGate& g : gates) {
      double s = 0;
      for (uint32_t j = 0; j < N; ++j) s += std::fabs(residual(g, j));
      out[g.code] = float(s);
    }
    return out;
  }
  // Eqs. 7 to 9: per-component mean and variance over all potential gates.
  std::vector<double> sum(N, 0.0), sum_sq(N, 0.0);
  const uint64_t count = gates.size();
  for (const PotentialGate& g : gates)
    for (uint32_t j = 0; j < N; ++j) {
      double r = residual(g, j);
      sum[j] += r;
      sum_sq[j] += r * r;
    }
  std::vector<LaplaceCost> model(N);
  for (uint32_t j = 0; j < N; ++j) {
    double mean = count ? sum[j] / double(count) : 0;
    double var = count > 1 ? (sum_sq[j] - double(count) * mean * mean) / double(count - 1) : 0;
    model[j] = laplace_cost(std::max(kMinScale, std::sqrt(std::max(var, 0.0) / 2)));
  }
  for (const PotentialGate& g : gates) {
    double s = 0;
    for (uint32_t j = 0; j < N; ++j) {
      double r = std::fabs(residual(g, j));
      s += r == 0 ? model[j].alpha : model[j].beta + r * model[j].gamma;
    }
    out[g.code] = float(s);
  }
  return out;
}

}  // namespace dmc
