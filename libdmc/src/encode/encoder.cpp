// encode_morph: problem set-up, PCA, rate control, final encode and the
// self-check that decodes the stream with the real decoder.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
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
#include "problem.h"
#include "stream_writer.h"

namespace dmc {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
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
  std::vector<double> target_max;  // per target frame
};

// Rate estimate in bits, from the rounded exact-PCA features (no refit).
double estimate_bits(const Problem& pr, const Pca& pca, const std::vector<double>& coef,
                     uint32_t ncoef, uint32_t n, int q8, const EncodeOptions& o) {
  Configuration c = configure(pr, pca, n, q8, o, &coef, ncoef);
  double bits = estimate_feature_bits(c.plan(), nullptr);
  return bits + 8.0 * double(c.basis.average_section.size() + (n ? c.basis.basis_section.size() : 0) + 32);
}

Status encode_exact(const Problem& pr, const Pca& pca, uint32_t n, int q8, const EncodeOptions& o,
                    Encoded* out) {
  Configuration c = configure(pr, pca, n, q8, o, nullptr, 0);
  // Steps a stream can carry are finite and in (0, 1e30) (spec section 5):
  // coordinates near float's range, or an extreme k, need others.
  for (uint32_t j = 0; j <= n; ++j) {
    const uint8_t* at = j == 0 ? c.basis.average_section.data() : c.basis.basis_section.data() + 5 * (j - 1);
    float step;
    std::memcpy(&step, at, 4);
    if (!(std::isfinite(step) && step > 0 && step < 1e30f)) {
      char msg[160];
      std::snprintf(msg, sizeof msg,
                    "the data's scale is outside what a stream can carry (a quantisation step of %g); "
                    "scale the model or change --bits", double(step));
      return Status::Error(msg);
    }
  }
  out->stream = write_stream(c.plan());

  // The self-check: what the real decoder makes of the stream is the result.
  std::vector<float> dec(size_t(pr.T) * pr.V * 3);
  dmc_decode_params p = {};
  p.indices = pr.indices->data();
  p.index_count = pr.indices->size();
  p.base_positions = pr.base.data();
  p.targets = dec.data();
  p.target_floats = dec.size();
  dmc_result r = dmc_decode(out->stream.data(), out->stream.size(), &p);
  if (r != DMC_OK)
    return Status::Error(std::string("internal error: own stream does not decode: ") +
                         (p.error_detail ? p.error_detail : dmc_result_string(r)));
  double e = pr.frame0_err_sq, mx = pr.base_max_err;
  const size_t frame = size_t(pr.V) * 3;
  out->target_max.assign(pr.T, 0.0);
  for (size_t f = 0; f < pr.T; ++f) {
    const float* got = dec.data() + f * frame;
    const float* target = pr.src_targets + f * frame;
    double& tmax = out->target_max[f];
    for (size_t i = 0; i < frame; i += 3) {
      double d2 = 0;
      for (int a = 0; a < 3; ++a) {
        double want = (double(pr.src_base[i + a]) + double(target[i + a])) - double(pr.src_dbase[i + a]);
        double d = double(got[i + a]) - want;
        d2 += d * d;
      }
      e += d2;
      tmax = std::max(tmax, d2);
    }
    tmax = std::sqrt(tmax);
    mx = std::max(mx, tmax);
  }
  if (!std::isfinite(e)) return Status::Error("decoded targets overflow float32: the data's scale is too large");
  out->err_sq = e;
  out->max_err = mx;
  return Status::Ok();
}

// Finest quantisation the search considers: k = 20 bits per edge length.
constexpr int kMaxQ8 = 20 * 256;

// Coarsest step (smallest q8) whose estimated error meets the budget.
int q8_for_budget(const Problem& pr, const Pca& pca, const std::vector<double>& coef, uint32_t ncoef,
                  uint32_t n, double budget_sq, double precision) {
  int lo = -8 * 256, hi = kMaxQ8;
  if (estimate_err_sq(pr, pca, coef, ncoef, n, q_of(pr, hi), precision) > budget_sq) return hi;
  while (hi - lo > 4) {
    int mid = (lo + hi) / 2;
    if (estimate_err_sq(pr, pca, coef, ncoef, n, q_of(pr, mid), precision) <= budget_sq) hi = mid;
    else lo = mid;
  }
  return hi;
}

// Relative difference of estimated sizes below the estimate's resolution.
constexpr double kEqualSize = 0.002;

struct Choice {
  uint32_t n = 0;
  int q8 = 0;
  double bits = std::numeric_limits<double>::infinity();
  double precision = 1.0;  // basis_precision the choice was made with
};

// Steps coarser than the high-rate balance pay off where the basis is a
// large part of the stream (few vertices per frame, low rates): at the
// chosen N, a few precisions are priced and the cheapest kept.
constexpr double kPrecisionScales[] = {1.5, 2.25};

void choose_precision(const Problem& pr, const Pca& pca, const EncodeOptions& o, double budget_sq,
                      const std::vector<double>& coef, uint32_t ncoef, Choice* c) {
  for (double scale : kPrecisionScales) {
    EncodeOptions trial = o;
    trial.basis_precision = o.basis_precision * scale;
    int q8 = q8_for_budget(pr, pca, coef, ncoef, c->n, budget_sq, trial.basis_precision);
    double bits = estimate_bits(pr, pca, coef, ncoef, c->n, q8, trial);
    if (bits < c->bits) *c = {c->n, q8, bits, trial.basis_precision};
  }
}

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
  std::vector<Choice> seen;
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
          seen.push_back({n, q8, bits});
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
  // Decoding costs 2N operations per output float: among the sizes the
  // estimate cannot tell apart from the smallest, the smallest N wins.
  Choice pick = best;
  for (const Choice& c : seen)
    if (c.bits <= best.bits * (1 + kEqualSize) && c.n < pick.n) pick = c;
  pick.precision = o.basis_precision;
  if (o.choose_basis_precision && size_t(pr.T) * pr.V * 3 <= kPricedFloats)
    choose_precision(pr, pca, o, budget_sq, coef, ncoef, &pick);
  return pick;
}

}  // namespace

struct EncodePlan {
  uint32_t V, T, n;
  int q8;
  double precision;
  Pca pca;
};

namespace {

// The plan's eigen-trajectories with this problem's own average and
// component energies: the bases differ by a quantisation noise well below
// the feature step, but that noise can outweigh small components' energy,
// and steps and limits follow the energies.
Pca reuse_pca(const EncodePlan& plan, const Problem& pr) {
  Pca pca = plan.pca;
  const uint32_t D = 3 * pr.T, R = uint32_t(pca.values.size());
  std::fill(pca.mean.begin(), pca.mean.end(), 0.0);
  for (uint32_t t = 0; t < pr.T; ++t)
    for (uint32_t v = 0; v < pr.V; ++v)
      for (uint32_t a = 0; a < 3; ++a) pca.mean[3 * t + a] += pr.disp[(size_t(t) * pr.V + v) * 3 + a];
  for (uint32_t r = 0; r < D; ++r) pca.mean[r] /= pr.V;
  double total = 0;
  for (uint32_t t = 0; t < pr.T; ++t)
    for (uint32_t v = 0; v < pr.V; ++v)
      for (uint32_t a = 0; a < 3; ++a) {
        double x = pr.disp[(size_t(t) * pr.V + v) * 3 + a] - pca.mean[3 * t + a];
        total += x * x;
      }
  // Energies of the leading components exactly; the tail keeps its shape.
  const uint32_t K = std::min(R, std::max<uint32_t>(64, 2 * plan.n + 16));
  std::vector<double> c = pca_coefficients(pca, pr.disp.data(), pr.V, K);
  double head = 0, old_tail = 0;
  for (uint32_t j = 0; j < K; ++j) {
    double e = 0;
    for (uint32_t v = 0; v < pr.V; ++v) e += c[size_t(v) * K + j] * c[size_t(v) * K + j];
    pca.values[j] = e;
    head += e;
  }
  for (uint32_t j = K; j < R; ++j) old_tail += pca.values[j];
  double tail = std::max(0.0, total - head);
  for (uint32_t j = K; j < R; ++j) pca.values[j] = old_tail > 0 ? pca.values[j] * tail / old_tail : 0.0;
  pca.total_energy = total;
  return pca;
}

double largest_coefficient(const Problem& pr, const Pca& pca) {
  const uint32_t R = uint32_t(pca.values.size()), K = std::min<uint32_t>(R, 64);
  std::vector<double> c = pca_coefficients(pca, pr.disp.data(), pr.V, K);
  double top = K < R ? std::sqrt(std::max(0.0, pca.values[K])) : 0.0;
  for (double x : c) top = std::max(top, std::fabs(x));
  return top;
}

// The finest step features allow: they must stay inside the coded range,
// with room for rounding, Q >= max |c| / 2^23. The leading components'
// largest coefficients are measured; the others are at most
// sqrt(lambda_j) <= sqrt(lambda_K).
int finest_q8(const Problem& pr, const Pca& pca) {
  const double top = largest_coefficient(pr, pca);
  return top > 0 ? std::min(kMaxQ8, int(std::floor(256 * std::log2(pr.mean_edge * std::exp2(23.0) / top)))) : kMaxQ8;
}

// Estimated stream bits for each of o.plan_base_errors: the budget loses
// that error in every frame, N grows where truncation then leaves too little
// room, and the step is chosen for the rest.
std::vector<double> bits_for_base_errors(const Problem& pr, const Pca& pca, const EncodeOptions& o,
                                         double budget_sq, uint32_t n_plan) {
  const uint32_t nmax = std::min<uint32_t>(uint32_t(pca.values.size()), 1024);
  const size_t count = o.plan_base_errors.size();
  std::vector<double> budget(count), out(count, std::numeric_limits<double>::infinity());
  std::vector<uint32_t> n(count, n_plan);
  std::vector<size_t> reachable;
  uint32_t ncoef = 0;
  for (size_t i = 0; i < count; ++i) {
    budget[i] = budget_sq - (double(pr.T) + 1) * o.plan_base_errors[i];
    while (n[i] < nmax && pr.base_err_sq + pca.truncation_sq(n[i]) > 0.9 * budget[i]) ++n[i];
    if (budget[i] > pr.base_err_sq + pca.truncation_sq(n[i])) {
      reachable.push_back(i);
      ncoef = std::max(ncoef, n[i]);
    }
  }
  if (reachable.empty()) return out;
  const std::vector<double> coef = pca_coefficients(pca, pr.disp.data(), pr.V, ncoef);
  std::atomic<size_t> next{0};
  std::vector<std::thread> pool;
  for (int w = 0; w < std::max(1, std::min<int>(pr.threads, int(reachable.size()))); ++w)
    pool.emplace_back([&] {
      for (size_t k; (k = next++) < reachable.size();) {
        const size_t i = reachable[k];
        int q8 = q8_for_budget(pr, pca, coef, ncoef, n[i], budget[i], o.basis_precision);
        out[i] = estimate_bits(pr, pca, coef, ncoef, n[i], q8, o);
      }
    });
  for (auto& t : pool) t.join();
  return out;
}

// Settles k (and N if need be) on the exact decoded error. The error above
// what quantisation cannot remove (base, truncation) scales as Q^2, so each
// step aims at the budget on that model; the smallest stream that meets the
// budget wins.
Status refine(const Problem& pr, const Pca& pca, const EncodeOptions& o, double budget_sq, uint32_t* n_io, int* q8_io,
              Encoded* best, uint32_t* exact) {
  uint32_t n = *n_io;
  int q8 = *q8_io;
  const uint32_t n_limit = std::min<uint32_t>(uint32_t(pca.values.size()), 1024);
  const int q_cap = finest_q8(pr, pca);
  bool have = false;
  Encoded enc;
  auto consider = [&](uint32_t nn, int qq) -> Status {
    Status st = encode_exact(pr, pca, nn, qq, o, &enc);
    ++*exact;
    if (!st.ok) return st;
    if (enc.err_sq <= budget_sq && (!have || enc.stream.size() < best->stream.size())) {
      *best = enc;
      *n_io = nn;
      *q8_io = qq;
      have = true;
    }
    return Status::Ok();
  };
  Status st = consider(n, q8);
  if (!st.ok) return st;
  for (int it = 0; it < 6; ++it) {
    double floor_sq = pr.base_err_sq + pca.truncation_sq(n);
    double quant = enc.err_sq - floor_sq, goal = 0.995 * budget_sq - floor_sq;
    bool close = enc.err_sq <= budget_sq && enc.err_sq >= 0.97 * budget_sq;
    if (close) break;
    if (goal <= 0.02 * budget_sq) {  // this N cannot get there: more components
      if (n >= n_limit) break;
      n = std::min(n_limit, n + std::max<uint32_t>(1, n / 8));
      st = consider(n, q8);
      if (!st.ok) return st;
      continue;
    }
    int step = quant > 0 ? int(std::lround(128 * std::log2(quant / goal))) : -256;
    step = std::max(-256, std::min(512, step));
    if (step == 0) step = enc.err_sq > budget_sq ? 4 : -4;
    int next = std::min(q_cap, q8 + step);
    if (next == q8) break;
    q8 = next;
    st = consider(n, q8);
    if (!st.ok) return st;
  }
  // The model failed (for example a noise floor): walk finer, then grow N.
  // A step so coarse that every feature rounds to zero leaves the error
  // unchanged: the walk then speeds up.
  for (int guard = 0, walk = 32; !have && guard < 64; ++guard) {
    double before = enc.err_sq;
    if (q8 < q_cap) {
      q8 = std::min(q_cap, q8 + walk);
      st = consider(n, q8);
      if (!st.ok) return st;
      if (enc.err_sq >= 0.999 * before) walk = std::min(1024, 2 * walk);
      if (have || enc.err_sq < 0.97 * before) continue;
    }
    if (n >= n_limit) break;
    n = std::min(n_limit, n + std::max<uint32_t>(1, n / 8));
    st = consider(n, q8);
    if (!st.ok) return st;
  }
  if (!have) {
    char msg[160];
    std::snprintf(msg, sizeof msg, "cannot reach the error target: the best found is %.5f%% (N=%u)",
                  pr.denom_sq > 0 ? 100.0 * std::sqrt(enc.err_sq / pr.denom_sq) : 0.0, n);
    return Status::Error(msg);
  }
  return Status::Ok();
}

double worst_ratio(const std::vector<double>& err, const std::vector<double>& bound) {
  double r = 0;
  for (size_t t = 0; t < err.size(); ++t) r = std::max(r, err[t] / bound[t]);
  return r;
}

// Per-target truncation error (largest vertex distance in each target's
// frame) of the first n components, for n = 0, 1, ... until every target is
// within |enough| of its bound or nmax is reached. Index n of the result.
std::vector<std::vector<double>> truncation_max(const Problem& pr, const Pca& pca, uint32_t nmax,
                                                const std::vector<double>& bound, double enough) {
  const uint32_t V = pr.V, T = pr.T;
  std::vector<double> coef = pca_coefficients(pca, pr.disp.data(), V, nmax);
  std::vector<float> r(size_t(V) * 3 * T);  // vertex-major trajectories minus the average
  for (uint32_t t = 0; t < T; ++t)
    for (uint32_t v = 0; v < V; ++v)
      for (uint32_t a = 0; a < 3; ++a)
        r[size_t(v) * 3 * T + 3 * t + a] = float(pr.disp[(size_t(t) * V + v) * 3 + a] - pca.mean[3 * t + a]);
  std::vector<std::vector<double>> out;
  for (uint32_t n = 0;; ++n) {
    std::vector<double> worst(T, 0.0);
    for (uint32_t v = 0; v < V; ++v) {
      const float* x = &r[size_t(v) * 3 * T];
      for (uint32_t t = 0; t < T; ++t) {
        double d2 = double(x[3 * t]) * x[3 * t] + double(x[3 * t + 1]) * x[3 * t + 1] + double(x[3 * t + 2]) * x[3 * t + 2];
        worst[t] = std::max(worst[t], d2);
      }
    }
    for (double& w : worst) w = std::sqrt(w);
    out.push_back(worst);
    if (n == nmax || worst_ratio(worst, bound) <= enough) return out;
    for (uint32_t v = 0; v < V; ++v) {
      float* x = &r[size_t(v) * 3 * T];
      const float c = float(coef[size_t(v) * nmax + n]);
      for (uint32_t d = 0; d < 3 * T; ++d) x[d] -= c * float(pca.vectors(d, n));
    }
  }
}

// Max-error rate control: N from the truncation error each target can
// afford, then the coarsest step whose decoded stream keeps every target
// within its bound, found by bisection on exact encodes (rounding is not
// monotone in the step, but the exact check makes every result valid).
// Among a few N the smallest stream wins.
Status refine_max_error(const Problem& pr, const Pca& pca, const EncodeOptions& o, const std::vector<double>& bound,
                        uint32_t* n_out, int* q8_out, Encoded* best, uint32_t* exact) {
  uint32_t nmax = 0;
  while (nmax < pca.values.size() && pca.values[nmax] > 1e-14 * pca.total_energy) ++nmax;
  nmax = std::min<uint32_t>(nmax, 1024);
  std::vector<std::vector<double>> trunc = truncation_max(pr, pca, nmax, bound, 0.25);
  std::vector<uint32_t> ns;
  for (double level : {0.6, 0.4, 0.25})
    for (uint32_t n = 0; n < trunc.size(); ++n)
      if (worst_ratio(trunc[n], bound) <= level) {
        if (std::find(ns.begin(), ns.end(), n) == ns.end()) ns.push_back(n);
        break;
      }
  if (ns.empty()) ns.push_back(uint32_t(trunc.size() - 1));
  const int q_cap = finest_q8(pr, pca);
  bool have = false;
  Encoded enc;
  auto meets = [&](uint32_t n, int q8, bool* ok) -> Status {
    Status st = encode_exact(pr, pca, n, q8, o, &enc);
    ++*exact;
    if (!st.ok) return st;
    *ok = worst_ratio(enc.target_max, bound) <= 1.0;
    if (*ok && (!have || enc.stream.size() < best->stream.size())) {
      *best = enc;
      *n_out = n;
      *q8_out = q8;
      have = true;
    }
    return Status::Ok();
  };
  for (uint32_t n : ns) {
    // Rounding error per coordinate is about Q / 2: start there.
    double room = 1e300;
    for (size_t t = 0; t < bound.size(); ++t) room = std::min(room, bound[t] - trunc[n][t]);
    room = std::max(room, 1e-3 * *std::min_element(bound.begin(), bound.end()));
    int q8 = std::min(q_cap, int(std::lround(256 * std::log2(pr.mean_edge / room))));
    bool ok = false;
    Status st = meets(n, q8, &ok);
    if (!st.ok) return st;
    int pass = ok ? q8 : INT32_MAX, fail = ok ? INT32_MIN : q8;
    for (int i = 0; i < 12 && (pass == INT32_MAX || fail == INT32_MIN); ++i) {
      int next = pass == INT32_MAX ? std::min(q_cap, fail + 256) : pass - 256;
      if (pass == INT32_MAX && fail >= q_cap) break;
      st = meets(n, next, &ok);
      if (!st.ok) return st;
      (ok ? pass : fail) = next;
    }
    if (pass == INT32_MAX) continue;
    while (fail != INT32_MIN && pass - fail > 16) {
      int mid = (pass + fail) / 2;
      st = meets(n, mid, &ok);
      if (!st.ok) return st;
      (ok ? pass : fail) = mid;
    }
  }
  if (!have) {
    char msg[200];
    std::snprintf(msg, sizeof msg, "cannot reach the max-error bound: the worst target is at %.3g times its bound (N=%u)",
                  worst_ratio(enc.target_max, bound), ns.back());
    return Status::Error(msg);
  }
  return Status::Ok();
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
  if (o.strategy > kS3 || o.cost > kCostEntropy || o.predictor > kPredGeometric)
    return Status::Error("unknown strategy, cost or predictor");
  if (!(o.basis_precision > 0) || !std::isfinite(o.basis_precision))
    return Status::Error("basis precision must be a positive number");
  int threads = o.threads > 0 ? o.threads : int(std::max(1u, std::thread::hardware_concurrency()));
  auto t0 = Clock::now();
  Problem pr;
  set_up(prim, threads, &pr);
  const bool reused = o.reuse_plan && o.reuse_plan->V == pr.V && o.reuse_plan->T == pr.T &&
                      o.mode == RateMode::kErrorTarget;
  auto report = [&](double f) {
    if (o.progress) o.progress(f);
  };
  Pca pca = reused ? reuse_pca(*o.reuse_plan, pr) : compute_pca(pr.disp.data(), pr.V, pr.T, threads, o.centre);
  report(0.3);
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
  } else if (o.mode == RateMode::kMaxError) {
    std::vector<double> bound = o.max_error;
    if (bound.size() == 1) bound.assign(pr.T, bound[0]);
    if (bound.size() != pr.T) return Status::Error("max-error bounds: one per target, or one for all");
    for (double b : bound) {
      if (!(b > 0) || !std::isfinite(b)) return Status::Error("max-error bound must be a positive number");
      if (b <= pr.base_max_err) return Status::Error("max-error bound is below the error of the base mesh alone");
    }
    s.seconds_search = seconds_since(t1);
    auto t2 = Clock::now();
    st = refine_max_error(pr, pca, o, bound, &n, &q8, &enc, &s.exact_encodes);
    if (!st.ok) return st;
    s.seconds_final = seconds_since(t2);
  } else {
    if (!(o.error_pct > 0) || !std::isfinite(o.error_pct))
      return Status::Error("error target must be a positive percentage");
    double budget_sq = std::pow(o.error_pct / 100.0, 2) * pr.denom_sq;
    if (pr.base_err_sq >= budget_sq)
      return Status::Error("error target is below the error of the base mesh alone");
    {
      uint32_t nmax = std::min<uint32_t>(uint32_t(pca.values.size()), 1024);
      double floor_sq = pr.base_err_sq + pca.truncation_sq(nmax);
      if (floor_sq >= budget_sq) {
        char msg[200];
        std::snprintf(msg, sizeof msg,
                      "error target below what %u components can reach: truncation alone leaves %.5f%%", nmax,
                      100.0 * std::sqrt(floor_sq / pr.denom_sq));
        return Status::Error(msg);
      }
    }
    Choice c;
    if (reused) {
      c.n = o.reuse_plan->n;
      c.q8 = o.reuse_plan->q8;
      c.precision = o.reuse_plan->precision;
      // The plan saw a raw base: when this base's error leaves the plan's N
      // too little room, N and k are chosen again on this budget.
      uint32_t nmax = std::min<uint32_t>(uint32_t(pca.values.size()), 1024);
      if (pr.base_err_sq + pca.truncation_sq(c.n) > 0.9 * budget_sq) {
        while (c.n < nmax && pr.base_err_sq + pca.truncation_sq(c.n) > 0.9 * budget_sq) ++c.n;
        std::vector<double> coef = pca_coefficients(pca, pr.disp.data(), pr.V, c.n);
        c.q8 = q8_for_budget(pr, pca, coef, c.n, c.n, budget_sq, c.precision);
      }
    } else {
      c = search(pr, pca, o, budget_sq, &s.candidates_tried);
    }
    report(0.6);
    s.seconds_search = seconds_since(t1);
    EncodeOptions chosen = o;
    chosen.basis_precision = c.precision;
    if (o.plan_only) {
      s.vertex_count = pr.V;
      s.target_count = pr.T;
      s.basis_size = c.n;
      s.quant_bits = c.q8 / 256.0;
      s.quant_step = q_of(pr, c.q8);
      if (!o.plan_base_errors.empty()) s.plan_bits = bits_for_base_errors(pr, pca, chosen, budget_sq, c.n);
      s.plan = std::make_shared<const EncodePlan>(EncodePlan{pr.V, pr.T, c.n, c.q8, c.precision, std::move(pca)});
      stream->clear();
      if (stats) *stats = s;
      return Status::Ok();
    }
    auto t2 = Clock::now();
    n = c.n;
    q8 = c.q8;
    st = refine(pr, pca, chosen, budget_sq, &n, &q8, &enc, &s.exact_encodes);
    if (!st.ok) return st;
    s.seconds_final = seconds_since(t2);
  }

  report(1.0);
  StreamHeader h;
  dmc_limits lim;
  dmc_default_limits(&lim);
  parse_header(enc.stream.data(), enc.stream.size(), lim, &h);
  s.vertex_count = pr.V;
  s.target_count = pr.T;
  s.basis_size = n;
  s.quant_bits = q8 / 256.0;
  s.quant_step = q_of(pr, q8);
  s.kg_error_pct = pr.denom_sq > 0 ? 100.0 * std::sqrt(enc.err_sq / pr.denom_sq) : 0.0;
  s.max_error = enc.max_err;
  s.target_max_error = enc.target_max;
  s.section_bytes[DMC_SECTION_HEADER] = h.header_bytes;
  for (int i = 0; i < kSectionCount; ++i) s.section_bytes[i + 1] = h.section_size[i];
  s.stream_bytes = enc.stream.size();
  *stream = std::move(enc.stream);
  if (stats) *stats = s;
  return Status::Ok();
}

}  // namespace dmc
