// encode_morph: problem set-up, PCA, rate control, final encode and the
// self-check that decodes the stream with the real decoder.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <thread>

#include "../common/format.h"
#include "../common/mesh_adjacency.h"
#include "../common/stream_header.h"
#include "../common/traversal.h"
#include "basis_coder.h"
#include "dmc/dmc_encode.h"
#include "feature_fit.h"
#include "gate_cost.h"
#include "gate_select.h"
#include "pca.h"
#include "stream_writer.h"

namespace dmc {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

struct Problem {
  uint32_t V = 0, T = 0;
  std::vector<double> disp;  // T x V x 3, original frames minus the decoded base
  double base_err_sq = 0, base_max_err = 0;
  double denom_sq = 0;       // ||B - B~||^2 over all F frames
  double mean_edge = 0;      // E(l)
  const std::vector<uint32_t>* indices = nullptr;
  uint32_t hash = 0;
  std::vector<uint32_t> tris, pos, offsets;
  std::vector<uint64_t> sorted;
  Adjacency adj;
  int threads = 1;
};

Status validate(const MorphPrimitive& p) {
  const uint64_t V = p.vertex_count;
  if (V == 0) return Status::Error("primitive has no vertices");
  if (p.base.size() != V * 3) return Status::Error("base position count differs from vertex count");
  if (p.targets.empty() || p.targets.size() % (V * 3) != 0)
    return Status::Error("target data is not a whole number of targets");
  if (!p.decoded_base.empty() && p.decoded_base.size() != V * 3)
    return Status::Error("decoded base has the wrong size");
  if (p.indices.size() % 3 != 0) return Status::Error("index count is not a multiple of 3");
  for (uint32_t i : p.indices)
    if (i >= V) return Status::Error("triangle index out of range");
  auto finite = [](const std::vector<float>& v) {
    for (float f : v)
      if (!std::isfinite(f)) return false;
    return true;
  };
  if (!finite(p.base) || !finite(p.targets) || !finite(p.decoded_base))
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
  pr->disp.resize(size_t(T) * V * 3);
  for (uint32_t t = 0; t < T; ++t)
    for (size_t i = 0; i < size_t(V) * 3; ++i) {
      size_t k = size_t(t) * V * 3 + i;
      pr->disp[k] = (double(p.base[i]) + double(p.targets[k])) - double(dbase[i]);
    }
  for (uint32_t v = 0; v < V; ++v) {
    double e = 0;
    for (int a = 0; a < 3; ++a) {
      double d = double(dbase[3 * v + a]) - double(p.base[3 * v + a]);
      e += d * d;
    }
    pr->base_err_sq += e;
    pr->base_max_err = std::max(pr->base_max_err, std::sqrt(e));
  }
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

struct Steps {
  double average;
  std::vector<double> basis;
};

// Equal rate-distortion slopes: a basis value's error is weighted by its
// component's energy lambda_j, an average value's by V, a feature's by 1, so
// steps of Q / sqrt(weight) balance them (scaled by basis_precision).
Steps steps_for(const Problem& pr, const Pca& pca, uint32_t n, double q, double precision) {
  Steps s;
  s.average = std::max(1e-30, precision * q / std::sqrt(double(pr.V)));
  s.basis.resize(n);
  for (uint32_t j = 0; j < n; ++j) {
    double lambda = std::max(pca.values[j], 1e-300);
    s.basis[j] = std::min(2.0, std::max(std::exp2(-22.0), precision * q / std::sqrt(lambda)));
  }
  return s;
}

double quant_err_sq(double x, double step) {
  double e = x - step * std::nearbyint(x / step);
  return e * e;
}

// Estimated squared error of a configuration, from the exact PCA: truncation
// + feature rounding + basis and average rounding weighted by their reach.
double estimate_err_sq(const Problem& pr, const Pca& pca, const std::vector<double>& coef,
                       uint32_t ncoef, uint32_t n, double q, double precision) {
  Steps s = steps_for(pr, pca, n, q, precision);
  double e = pr.base_err_sq + pca.truncation_sq(n);
  for (uint32_t v = 0; v < pr.V; ++v)
    for (uint32_t j = 0; j < n; ++j) e += quant_err_sq(coef[size_t(v) * ncoef + j], q);
  for (uint32_t j = 0; j < n; ++j) {
    double b = 0;
    for (uint32_t r = 0; r < pca.dim; ++r) b += quant_err_sq(pca.vectors(r, j), s.basis[j]);
    e += b * pca.values[j];
  }
  double a = 0;
  for (uint32_t r = 0; r < pca.dim; ++r) a += quant_err_sq(pca.mean[r], s.average);
  return e + a * pr.V;
}

struct Encoded {
  std::vector<uint8_t> stream;
  double err_sq = 0, max_err = 0;
};

StreamHeader header_for(const Problem& pr, uint32_t n, int q8, const EncodeOptions& o) {
  StreamHeader h;
  h.strategy = o.strategy;
  h.cost = o.cost;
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
  std::vector<float> costs = gate_costs(pr.adj, feats.data(), n, o.cost);
  return select_gates(pr.adj, costs, o.strategy);
}

// Rate estimate in bits, from the rounded exact-PCA features (no refit).
double estimate_bits(const Problem& pr, const Pca& pca, const std::vector<double>& coef,
                     uint32_t ncoef, uint32_t n, int q8, const EncodeOptions& o) {
  double q = q_of(pr, q8);
  Steps s = steps_for(pr, pca, n, q, o.basis_precision);
  CodedBasis cb = code_basis(pca, n, q, s.average, s.basis);
  std::vector<int32_t> feats(size_t(pr.V) * n);
  const double cap = double(kMaxCodedMagnitude);
  for (uint32_t v = 0; v < pr.V; ++v)
    for (uint32_t j = 0; j < n; ++j)
      feats[size_t(v) * n + j] =
          int32_t(std::max(-cap, std::min(cap, std::nearbyint(coef[size_t(v) * ncoef + j] / q))));
  std::vector<uint32_t> chosen = choose_gates(pr, feats, n, o);
  StreamPlan plan;
  plan.header = header_for(pr, n, q8, o);
  plan.adjacency = &pr.adj;
  plan.features = feats.data();
  plan.chosen = chosen.empty() ? nullptr : chosen.data();
  plan.basis = &cb;
  double bits = estimate_feature_bits(plan, nullptr);
  return bits + 8.0 * double(cb.average_section.size() + (n ? cb.basis_section.size() : 0) + 32);
}

Status encode_exact(const Problem& pr, const Pca& pca, uint32_t n, int q8, const EncodeOptions& o,
                    Encoded* out) {
  double q = q_of(pr, q8);
  Steps s = steps_for(pr, pca, n, q, o.basis_precision);
  CodedBasis cb = code_basis(pca, n, q, s.average, s.basis);
  std::vector<int32_t> feats = fit_features(pr.disp.data(), pr.V, pr.T, cb, pr.threads);
  std::vector<uint32_t> chosen = choose_gates(pr, feats, n, o);
  StreamPlan plan;
  plan.header = header_for(pr, n, q8, o);
  plan.adjacency = &pr.adj;
  plan.features = feats.data();
  plan.chosen = chosen.empty() ? nullptr : chosen.data();
  plan.basis = &cb;
  out->stream = write_stream(plan);

  // The self-check: what the real decoder makes of the stream is the result.
  std::vector<float> dec(size_t(pr.T) * pr.V * 3);
  dmc_decode_params p = {};
  p.indices = pr.indices->data();
  p.index_count = pr.indices->size();
  p.targets = dec.data();
  p.target_floats = dec.size();
  dmc_result r = dmc_decode(out->stream.data(), out->stream.size(), &p);
  if (r != DMC_OK)
    return Status::Error(std::string("internal error: own stream does not decode: ") +
                         (p.error_detail ? p.error_detail : dmc_result_string(r)));
  double e = pr.base_err_sq, mx = pr.base_max_err;
  for (size_t i = 0; i < dec.size(); i += 3) {
    double d2 = 0;
    for (int a = 0; a < 3; ++a) {
      double d = double(dec[i + a]) - pr.disp[i + a];
      d2 += d * d;
    }
    e += d2;
    mx = std::max(mx, std::sqrt(d2));
  }
  out->err_sq = e;
  out->max_err = mx;
  return Status::Ok();
}

// Coarsest step (smallest q8) whose estimated error meets the budget.
int q8_for_budget(const Problem& pr, const Pca& pca, const std::vector<double>& coef, uint32_t ncoef,
                  uint32_t n, double budget_sq, double precision) {
  int lo = -8 * 256, hi = 24 * 256;
  if (estimate_err_sq(pr, pca, coef, ncoef, n, q_of(pr, hi), precision) > budget_sq) return hi;
  while (hi - lo > 4) {
    int mid = (lo + hi) / 2;
    if (estimate_err_sq(pr, pca, coef, ncoef, n, q_of(pr, mid), precision) <= budget_sq) hi = mid;
    else lo = mid;
  }
  return hi;
}

struct Choice {
  uint32_t n = 0;
  int q8 = 0;
  double bits = std::numeric_limits<double>::infinity();
};

Choice search(const Problem& pr, const Pca& pca, const EncodeOptions& o, double budget_sq,
              uint32_t* tried) {
  uint32_t nmax = 0;
  while (nmax < pca.values.size() && pca.values[nmax] > 1e-12 * pca.total_energy) ++nmax;
  nmax = std::min<uint32_t>(nmax, 1024);
  uint32_t nlo = 0;
  while (nlo < nmax && pr.base_err_sq + pca.truncation_sq(nlo) > 0.9 * budget_sq) ++nlo;
  uint32_t span = std::min(nmax - nlo, std::max<uint32_t>(16, nlo));
  std::vector<double> coef = pca_coefficients(pca, pr.disp.data(), pr.V, nlo + span);
  const uint32_t ncoef = nlo + span;

  std::mutex mu;
  Choice best;
  std::vector<uint32_t> done;
  auto evaluate = [&](const std::vector<uint32_t>& ns) {
    std::vector<uint32_t> todo;
    for (uint32_t n : ns)
      if (std::find(done.begin(), done.end(), n) == done.end()) {
        todo.push_back(n);
        done.push_back(n);
      }
    std::vector<std::thread> pool;
    size_t next = 0;
    int nt = std::max(1, std::min<int>(pr.threads, int(todo.size())));
    for (int w = 0; w < nt; ++w)
      pool.emplace_back([&] {
        for (;;) {
          uint32_t n;
          {
            std::lock_guard<std::mutex> lock(mu);
            if (next >= todo.size()) return;
            n = todo[next++];
          }
          int q8 = q8_for_budget(pr, pca, coef, ncoef, n, budget_sq, o.basis_precision);
          double bits = estimate_bits(pr, pca, coef, ncoef, n, q8, o);
          std::lock_guard<std::mutex> lock(mu);
          ++*tried;
          if (bits < best.bits || (bits == best.bits && n < best.n)) best = {n, q8, bits};
        }
      });
    for (auto& th : pool) th.join();
  };
  std::vector<uint32_t> grid;
  for (uint32_t i = 0; i <= 7; ++i) grid.push_back(nlo + (span * i + 3) / 7);
  evaluate(grid);
  for (uint32_t step = std::max<uint32_t>(1, span / 14); ; step /= 2) {
    uint32_t c = best.n;
    std::vector<uint32_t> around;
    if (c >= nlo + step) around.push_back(c - step);
    if (c + step <= nlo + span) around.push_back(c + step);
    evaluate(around);
    if (step == 1) break;
  }
  return best;
}

}  // namespace

double FrameError::kg_pct() const {
  return energy_sq > 0 ? 100.0 * std::sqrt(err_sq / energy_sq) : (err_sq > 0 ? 100.0 : 0.0);
}

void FrameError::add(const FrameError& o) {
  err_sq += o.err_sq;
  energy_sq += o.energy_sq;
  max_error = std::max(max_error, o.max_error);
}

FrameError frame_error(uint32_t V, uint32_t T, const float* base, const float* targets,
                       const float* dbase, const float* dtargets) {
  FrameError e;
  for (uint32_t f = 0; f <= T; ++f) {
    double mean[3] = {0, 0, 0}, sq[3] = {0, 0, 0};
    for (uint32_t v = 0; v < V; ++v) {
      double d2 = 0;
      for (int a = 0; a < 3; ++a) {
        size_t i = 3 * size_t(v) + a;
        size_t k = (size_t(f ? f - 1 : 0) * V + v) * 3 + a;
        double x = double(base[i]) + (f ? double(targets[k]) : 0.0);
        double y = double(dbase[i]) + (f ? double(dtargets[k]) : 0.0);
        mean[a] += x;
        sq[a] += x * x;
        d2 += (x - y) * (x - y);
      }
      e.err_sq += d2;
      e.max_error = std::max(e.max_error, std::sqrt(d2));
    }
    if (V)
      for (int a = 0; a < 3; ++a) e.energy_sq += sq[a] - mean[a] * mean[a] / V;
  }
  return e;
}

Status encode_morph(const MorphPrimitive& prim, const EncodeOptions& o, std::vector<uint8_t>* stream,
                    EncodeStats* stats) {
  Status st = validate(prim);
  if (!st.ok) return st;
  if (o.strategy > kS3 || o.cost > kCostEntropy) return Status::Error("unknown strategy or cost");
  if (!(o.basis_precision > 0) || !std::isfinite(o.basis_precision))
    return Status::Error("basis precision must be a positive number");
  int threads = o.threads > 0 ? o.threads : int(std::max(1u, std::thread::hardware_concurrency()));
  auto t0 = Clock::now();
  Problem pr;
  set_up(prim, threads, &pr);
  Pca pca = compute_pca(pr.disp.data(), pr.V, pr.T, threads);
  EncodeStats s;
  s.seconds_pca = seconds_since(t0);
  auto t1 = Clock::now();

  uint32_t n;
  int q8;
  Encoded enc;
  if (o.mode == RateMode::kFixed) {
    if (!std::isfinite(o.quant_bits) || std::fabs(o.quant_bits) > 100)
      return Status::Error("quantisation bits out of range");
    n = std::min<uint32_t>(o.basis_size, std::min<uint32_t>(3 * pr.T, uint32_t(pca.values.size())));
    if (o.basis_size > 1024) return Status::Error("basis size above 1024");
    q8 = int(std::lround(o.quant_bits * 256));
    s.seconds_search = 0;
    auto t2 = Clock::now();
    st = encode_exact(pr, pca, n, q8, o, &enc);
    if (!st.ok) return st;
    s.seconds_final = seconds_since(t2);
  } else {
    if (!(o.error_pct > 0) || !std::isfinite(o.error_pct))
      return Status::Error("error target must be a positive percentage");
    double budget_sq = std::pow(o.error_pct / 100.0, 2) * pr.denom_sq;
    if (pr.base_err_sq >= budget_sq)
      return Status::Error("error target is below the error of the base mesh alone");
    Choice c = search(pr, pca, o, budget_sq, &s.candidates_tried);
    s.seconds_search = seconds_since(t1);
    auto t2 = Clock::now();
    n = c.n;
    q8 = c.q8;
    // The estimate is conservative; settle k on the exact decoded error:
    // finer until the target holds, then coarser while it still holds.
    st = encode_exact(pr, pca, n, q8, o, &enc);
    if (!st.ok) return st;
    int guard = 0;
    while (enc.err_sq > budget_sq && guard++ < 64) {
      q8 += 32;
      st = encode_exact(pr, pca, n, q8, o, &enc);
      if (!st.ok) return st;
    }
    if (enc.err_sq > budget_sq) return Status::Error("cannot reach the error target");
    int lo = q8 - 256;  // may fail
    int hi = q8;        // holds
    Encoded trial;
    for (int i = 0; i < 4 && hi - lo > 8; ++i) {
      int mid = (lo + hi) / 2;
      st = encode_exact(pr, pca, n, mid, o, &trial);
      if (!st.ok) return st;
      if (trial.err_sq <= budget_sq) {
        hi = mid;
        if (trial.stream.size() <= enc.stream.size()) {
          enc = std::move(trial);
          q8 = mid;
        }
      } else {
        lo = mid;
      }
    }
    s.seconds_final = seconds_since(t2);
  }

  StreamHeader h;
  dmc_limits lim;
  dmc_default_limits(&lim);
  parse_header(enc.stream.data(), enc.stream.size(), lim, &h);
  s.vertex_count = pr.V;
  s.target_count = pr.T;
  s.basis_size = n;
  s.quant_bits = q8 / 256.0;
  s.kg_error_pct = pr.denom_sq > 0 ? 100.0 * std::sqrt(enc.err_sq / pr.denom_sq) : 0.0;
  s.max_error = enc.max_err;
  s.section_bytes[DMC_SECTION_HEADER] = h.header_bytes;
  for (int i = 0; i < kSectionCount; ++i) s.section_bytes[i + 1] = h.section_size[i];
  s.stream_bytes = enc.stream.size();
  *stream = std::move(enc.stream);
  if (stats) *stats = s;
  return Status::Ok();
}

}  // namespace dmc
