#include "problem.h"

#include <algorithm>
#include <cmath>

#include "../common/format.h"
#include "../common/traversal.h"
#include "feature_fit.h"
#include "gate_cost.h"
#include "gate_select.h"

namespace dmc {

Status validate(const MorphPrimitive& p) {
  const uint64_t V = p.vertex_count;
  if (V == 0) return Status::Error("primitive has no vertices");
  if (p.base.size() != V * 3) return Status::Error("base position count differs from vertex count");
  if (p.targets.empty() || p.targets.size() % (V * 3) != 0)
    return Status::Error("target data is not a whole number of targets");
  if (!p.decoded_base.empty() && p.decoded_base.size() != V * 3)
    return Status::Error("decoded base has the wrong size");
  if (!p.predictor_positions.empty() && p.predictor_positions.size() != V * 3)
    return Status::Error("predictor positions have the wrong size");
  if (p.indices.size() % 3 != 0) return Status::Error("index count is not a multiple of 3");
  for (uint32_t i : p.indices)
    if (i >= V) return Status::Error("triangle index out of range");
  auto finite = [](const std::vector<float>& v) {
    for (float f : v)
      if (!std::isfinite(f)) return false;
    return true;
  };
  if (!finite(p.base) || !finite(p.targets) || !finite(p.decoded_base) || !finite(p.predictor_positions))
    return Status::Error("positions contain NaN or infinity");
  dmc_limits lim;
  dmc_default_limits(&lim);
  if (V > lim.max_vertices) return Status::Error("too many vertices for one stream");
  if (p.target_count() > lim.max_targets) return Status::Error("too many targets for one stream");
  if (p.indices.size() / 3 > lim.max_triangles) return Status::Error("too many triangles");
  return Status::Ok();
}

void set_up(const MorphPrimitive& p, int threads, Problem* pr) {
  const uint32_t V = p.vertex_count, T = p.target_count();
  pr->V = V;
  pr->T = T;
  pr->threads = threads;
  const std::vector<float>& dbase = p.decoded_base.empty() ? p.base : p.decoded_base;
  pr->base = p.predictor_positions.empty() ? dbase : p.predictor_positions;
  pr->src_base = p.base.data();
  pr->src_targets = p.targets.data();
  pr->src_dbase = dbase.data();
  if (p.keep_displacements) {
    pr->disp = p.targets;
  } else {
    pr->disp.resize(size_t(T) * V * 3);
    for (uint32_t t = 0; t < T; ++t)
      for (size_t i = 0; i < size_t(V) * 3; ++i) {
        size_t k = size_t(t) * V * 3 + i;
        pr->disp[k] = float((double(p.base[i]) + double(p.targets[k])) - double(dbase[i]));
      }
  }
  for (uint32_t v = 0; v < V; ++v) {
    double e = 0;
    for (int a = 0; a < 3; ++a) {
      double d = double(dbase[3 * v + a]) - double(p.base[3 * v + a]);
      e += d * d;
    }
    pr->frame0_err_sq += e;
    pr->base_max_err = std::max(pr->base_max_err, std::sqrt(e));
  }
  pr->base_err_sq = p.keep_displacements ? pr->frame0_err_sq * (double(T) + 1) : pr->frame0_err_sq;
  // Denominator of Eq. 16: every frame against its own per-axis mean.
  for (uint32_t f = 0; f <= T; ++f) {
    double mean[3] = {0, 0, 0}, sq[3] = {0, 0, 0};
    for (uint32_t v = 0; v < V; ++v)
      for (int a = 0; a < 3; ++a) {
        double x = double(p.base[3 * v + a]) + (f ? double(p.targets[(size_t(f - 1) * V + v) * 3 + a]) : 0.0);
        mean[a] += x;
        sq[a] += x * x;
      }
    for (int a = 0; a < 3; ++a) pr->denom_sq += sq[a] - mean[a] * mean[a] / V;
  }
  if (!(pr->denom_sq > 0)) {
    // Every frame is a single point (one vertex, or all vertices together):
    // Eq. 16 is undefined, so measure the error against the frames' energy
    // about the origin instead.
    for (uint32_t f = 0; f <= T; ++f)
      for (size_t i = 0; i < size_t(V) * 3; ++i) {
        double x = double(p.base[i]) + (f ? double(p.targets[size_t(f - 1) * V * 3 + i]) : 0.0);
        pr->denom_sq += x * x;
      }
    if (!(pr->denom_sq > 0)) pr->denom_sq = 1;
  }
  pr->indices = &p.indices;
  pr->hash = dmc_connectivity_hash(p.indices.data(), p.indices.size());
  uint32_t M = uint32_t(p.indices.size() / 3);
  pr->tris.resize(size_t(M) * 3);
  pr->sorted.resize(size_t(M) * 3);
  pr->pos.resize(size_t(M) * 3);
  pr->offsets.resize(size_t(V) + 1);
  AdjacencyStorage st{pr->tris.data(), pr->sorted.data(), pr->pos.data(), pr->offsets.data()};
  build_adjacency(p.indices.data(), M, V, st, &pr->adj);

  // E(l): mean length of the unique edges, over all frames.
  const Adjacency& adj = pr->adj;
  std::vector<uint32_t> edges;  // one slot per unique edge
  for (uint32_t s = 0; s < 3 * adj.triangle_count; ++s)
    if (adj.neighbour(s, 0) == kNone) edges.push_back(s);
  double total = 0;
  for (uint32_t f = 0; f <= T && !edges.empty(); ++f) {
    auto pos_of = [&](uint32_t v, int a) {
      return double(p.base[3 * v + a]) + (f ? double(p.targets[(size_t(f - 1) * V + v) * 3 + a]) : 0.0);
    };
    for (uint32_t s : edges) {
      uint32_t a = adj.edge_a(s), b = adj.edge_b(s);
      double d2 = 0;
      for (int k = 0; k < 3; ++k) {
        double d = pos_of(a, k) - pos_of(b, k);
        d2 += d * d;
      }
      total += std::sqrt(d2);
    }
  }
  if (!edges.empty()) pr->mean_edge = total / (double(edges.size()) * (T + 1));
  if (!(pr->mean_edge > 0)) {
    // No edges: scale by the spread of the frames instead.
    pr->mean_edge = std::sqrt(pr->denom_sq / (double(V) * (T + 1))) / 64;
    if (!(pr->mean_edge > 0)) pr->mean_edge = 1;
  }
}

double q_of(const Problem& pr, int q8) { return pr.mean_edge * std::exp2(-q8 / 256.0); }


Steps steps_for(const Problem& pr, const Pca& pca, uint32_t n, double q, double precision) {
  Steps s;
  // ... but never so fine that a value leaves the coded integer range.
  double top = 0;
  for (double m : pca.mean) top = std::max(top, std::fabs(m));
  s.average = std::max({1e-30, precision * q / std::sqrt(double(pr.V)), top / std::exp2(22.0)});
  s.basis.resize(n);
  for (uint32_t j = 0; j < n; ++j) {
    double lambda = std::max(pca.values[j], 1e-300);
    s.basis[j] = std::min(2.0, std::max(std::exp2(-22.0), precision * q / std::sqrt(lambda)));
  }
  return s;
}

StreamHeader header_for(const Problem& pr, uint32_t n, int q8, const EncodeOptions& o) {
  StreamHeader h;
  h.strategy = o.strategy;
  h.cost = o.cost;
  h.predictor = o.predictor;
  h.base_hash = dmc_base_hash(pr.base.data(), pr.base.size());
  h.quant_bits_q8 = int16_t(q8);
  h.connectivity_hash = pr.hash;
  h.vertex_count = pr.V;
  h.triangle_count = uint32_t(pr.indices->size() / 3);
  h.target_count = pr.T;
  h.basis_size = n;
  return h;
}

std::vector<uint32_t> choose_gates(const Problem& pr, const std::vector<int32_t>& feats, uint32_t n,
                                   const EncodeOptions& o) {
  if (o.strategy == kS0 || n == 0) return {};
  std::vector<float> costs =
      gate_costs(pr.adj, feats.data(), n, o.cost, o.predictor == kPredGeometric ? pr.base.data() : nullptr);
  return select_gates(pr.adj, costs, o.strategy);
}

StreamPlan Configuration::plan() const {
  StreamPlan p;
  p.header = header;
  p.adjacency = adjacency;
  p.features = features.data();
  p.chosen = chosen.empty() ? nullptr : chosen.data();
  p.basis = &basis;
  p.base = base;
  p.real = real.empty() ? nullptr : real.data();
  p.gram = gram.empty() ? nullptr : gram.data();
  p.lambda = lambda;
  return p;
}

Configuration configure(const Problem& pr, const Pca& pca, uint32_t n, int q8, const EncodeOptions& o,
                        const std::vector<double>* coef, uint32_t ncoef) {
  Configuration c;
  double q = q_of(pr, q8);
  Steps s = steps_for(pr, pca, n, q, o.basis_precision);
  c.basis = code_basis(pca, n, q, s.average, s.basis);
  if (coef) {
    c.features.resize(size_t(pr.V) * n);
    const double cap = double(kMaxCodedMagnitude);
    for (uint32_t v = 0; v < pr.V; ++v)
      for (uint32_t j = 0; j < n; ++j)
        c.features[size_t(v) * n + j] =
            int32_t(std::max(-cap, std::min(cap, std::nearbyint((*coef)[size_t(v) * ncoef + j] / q))));
  } else {
    bool rdo = o.rdo > 0 && n > 0;
    c.features = fit_features(pr.disp.data(), pr.V, pr.T, c.basis, pr.threads, rdo ? &c.real : nullptr,
                              rdo ? &c.gram : nullptr);
    // At high rate one bit buys ln(2)/6 of a squared step of error.
    c.lambda = rdo ? o.rdo * std::log(2.0) / 6 : 0;
  }
  c.chosen = choose_gates(pr, c.features, n, o);
  c.header = header_for(pr, n, q8, o);
  c.adjacency = &pr.adj;
  c.base = pr.base.data();
  return c;
}

}  // namespace dmc
