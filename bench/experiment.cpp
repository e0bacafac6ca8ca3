// Codec-design experiments: records the real traversal of a dataset at a
// given (N, k) and scores alternative context models with exact adaptive bit
// costs, without changing the format. Not part of the product.
//
//   dmc_experiment FILE.glb N K
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include "common/int_coder.h"
#include "common/prediction.h"
#include "common/range_coder.h"
#include "common/residual_coder.h"
#include "common/temporal_coder.h"
#include "common/traversal.h"
#include "encode/pca.h"
#include "encode/problem.h"
#include "gltf/accessor.h"
#include "gltf/document.h"
#include "gltf/morph_file.h"

using namespace dmc;

namespace {

// Context helpers of earlier model designs, kept here for comparison.
constexpr int kResidualContexts = 9;
struct OldModels {
  IntModel* seed;
  IntModel* gate;
};
inline int prev_bucket(int32_t previous) {
  uint32_t a = magnitude(previous);
  return a == 0 ? 0 : (a <= 2 ? 1 : 2);
}
inline int temporal_context(int32_t r) { return prev_bucket(r); }
struct ActivityTracker {
  uint64_t total = 0, count = 0;
  int bucket(uint32_t a1, uint32_t a2, uint32_t a3) const {
    if (count == 0) return 1;
    uint64_t s = uint64_t(a1) + a2 + a3, m3 = 3 * (total / count);
    return 2 * s < m3 ? 0 : (s <= 2 * m3 ? 1 : 2);
  }
  void add(uint32_t a) { total += a; ++count; }
};
inline uint32_t activity_of(const int32_t* r, uint32_t n) {
  uint64_t s = 0;
  for (uint32_t j = 0; j < n; ++j) s += magnitude(r[j]);
  return s > (1u << 20) ? (1u << 20) : uint32_t(s);
}
struct OldTemporal {
  IntModel ctx[3];
};

struct Event {
  int kind;  // 0 seed, 1 gate, 2 isolated
  uint32_t v, a, b, c;
  int n;
  GateWeights w;
};

struct Recorder {
  const Configuration* cfg;
  const float* base;
  std::vector<Event> events;
  void seed(uint32_t v, const uint32_t* known, int n) {
    events.push_back({0, v, n > 0 ? known[0] : 0, n > 1 ? known[1] : 0, 0, n, {}});
  }
  bool flag(const Gate& g) { return cfg->chosen.empty() || cfg->chosen[g.v4] == g.code; }
  void predict(const Gate& g) {
    GateWeights w = geometric_weights(base + 3 * g.v1, base + 3 * g.v2, base + 3 * g.v3, base + 3 * g.v4);
    events.push_back({1, g.v4, g.v1, g.v2, g.v3, 3, w});
  }
  bool failed() const { return false; }
};

int bucket4(uint64_t m) { return m == 0 ? 0 : m <= 2 ? 1 : m <= 6 ? 2 : 3; }
int bucket_log(uint64_t m, int cap) {
  int b = 0;
  while (m > 0 && b < cap) {
    ++b;
    m >>= 1;
  }
  return b;
}

// A context function: (component j, previous residual at this vertex, the
// residuals of component j at the gate's vertices, activity bucket) -> index.
using CtxFn = std::function<int(uint32_t j, int32_t prev, int32_t r1, int32_t r2, int32_t r3, int act)>;

double score(const std::vector<Event>& ev, const std::vector<int32_t>& C, uint32_t N, int nctx, const CtxFn& ctx,
             double* seed_bits_out = nullptr) {
  std::vector<IntModel> seed(N), gate(size_t(N) * nctx);
  std::vector<int32_t> res(C.size(), 0);
  std::vector<uint32_t> activity(C.size() / std::max(N, 1u), 0);
  ActivityTracker tr;
  BitCost cost, seed_cost;
  std::vector<int32_t> r(N);
  for (const Event& e : ev) {
    const int32_t* row = C.data() + size_t(e.v) * N;
    if (e.kind != 1) {
      const int32_t* rows[2] = {C.data() + size_t(e.a) * N, C.data() + size_t(e.b) * N};
      for (uint32_t j = 0; j < N; ++j) {
        int32_t x = int32_t(row[j] - seed_prediction(rows, e.n, j));
        encode_int(seed_cost, seed[j], x);
      }
      continue;
    }
    const int32_t *A = C.data() + size_t(e.a) * N, *B = C.data() + size_t(e.b) * N, *Cc = C.data() + size_t(e.c) * N;
    int act = tr.bucket(activity[e.a], activity[e.b], activity[e.c]);
    int32_t prev = 0;
    for (uint32_t j = 0; j < N; ++j) {
      r[j] = int32_t(row[j] - gate_prediction(A, B, Cc, j, e.w));
      int c = ctx(j, prev, res[size_t(e.a) * N + j], res[size_t(e.b) * N + j], res[size_t(e.c) * N + j], act);
      encode_int(cost, gate[size_t(j) * nctx + c], r[j]);
      res[size_t(e.v) * N + j] = r[j];
      prev = r[j];
    }
    uint32_t a = activity_of(r.data(), N);
    activity[e.v] = a;
    tr.add(a);
  }
  if (seed_bits_out) *seed_bits_out = seed_cost.bits();
  return cost.bits() + seed_cost.bits();
}

// Shared models across components, indexed by an expected magnitude built
// from a per-component running mean and the gate vertices' residuals.
double score_shared(const std::vector<Event>& ev, const std::vector<int32_t>& C, uint32_t N, int wm, int wn, int wp,
                    int shift, int groups, int extra = 0) {
  const int kBuckets = 24;
  std::vector<IntModel> seed(N), models(size_t(kBuckets) * groups * 3);
  std::vector<uint32_t> activity(C.size() / std::max(N, 1u), 0);
  ActivityTracker tr;
  std::vector<int32_t> rv(N);
  std::vector<int32_t> res(C.size(), 0);
  std::vector<uint32_t> mean(N, 16);
  BitCost cost;
  auto mag = [](int32_t x) { return uint64_t(x < 0 ? -int64_t(x) : x); };
  for (const Event& e : ev) {
    const int32_t* row = C.data() + size_t(e.v) * N;
    if (e.kind != 1) {
      const int32_t* rows[2] = {C.data() + size_t(e.a) * N, C.data() + size_t(e.b) * N};
      for (uint32_t j = 0; j < N; ++j) encode_int(cost, seed[j], int32_t(row[j] - seed_prediction(rows, e.n, j)));
      continue;
    }
    const int32_t *A = C.data() + size_t(e.a) * N, *B = C.data() + size_t(e.b) * N, *Cc = C.data() + size_t(e.c) * N;
    int act = extra == 1 ? tr.bucket(activity[e.a], activity[e.b], activity[e.c]) : 0;
    uint64_t prev_scaled = 0;
    for (uint32_t j = 0; j < N; ++j) {
      int64_t sgn0 = int64_t(res[size_t(e.a) * N + j]) + res[size_t(e.b) * N + j] - res[size_t(e.c) * N + j];
      int64_t corr = 0;
      if (extra == 4) corr = floor_div(sgn0 + 2, 4);
      if (extra == 5) corr = floor_div(sgn0 + 1, 2);
      if (extra == 6) corr = floor_div(3 * sgn0 + 4, 8);
      int32_t r = int32_t(row[j] - gate_prediction(A, B, Cc, j, e.w) - corr);
      uint64_t nb = mag(res[size_t(e.a) * N + j]) + mag(res[size_t(e.b) * N + j]) + mag(res[size_t(e.c) * N + j]);
      // expected |r| in 1/16 units
      uint64_t est = (wm * uint64_t(mean[j]) + wn * nb * 16 / 3 + wp * prev_scaled) / uint64_t(wm + wn + wp);
      int b = 0;
      uint64_t x = est;
      while (x >= 2 && b < kBuckets - 2) { x = (x * 181) >> 8; ++b; }  // half-octave steps
      int g = groups == 1 ? 0 : (j < 4 ? 0 : (j < 16 || groups == 2 ? 1 : 2));
      IntModel& mdl = models[(size_t(g) * 3 + act) * kBuckets + b];
      if (extra >= 2) {
        // sign from the neighbours' residual signs
        int64_t sgn = int64_t(res[size_t(e.a) * N + j]) + res[size_t(e.b) * N + j] - res[size_t(e.c) * N + j];
        if (extra >= 4) sgn -= 2 * corr;
        int sc = sgn > 0 ? 1 : (sgn < 0 ? 2 : 0);
        if (extra == 3) sc = sgn < -2 ? 0 : sgn < 0 ? 1 : sgn == 0 ? 2 : sgn <= 2 ? 3 : 4;
        cost.encode(mdl.nonzero, r != 0);
        if (r != 0) {
          cost.encode(models[sc].sign, r < 0);
          uint32_t mg = uint32_t(r < 0 ? -int64_t(r) : r);
          int ee = bit_length(mg) - 1;
          for (int i = 0; i < ee; ++i) cost.encode(mdl.prefix[i], 1);
          if (ee < kMaxExpBits) cost.encode(mdl.prefix[ee], 0);
          if (ee > 0) {
            uint32_t rest = mg - (1u << ee);
            cost.encode(mdl.top[ee], int((rest >> (ee - 1)) & 1));
            if (ee > 1) cost.encode_direct(0, ee - 1);
          }
        }
      } else {
        encode_int(cost, mdl, r);
      }
      rv[j] = r;
      res[size_t(e.v) * N + j] = int32_t(r + corr);
      uint64_t m16 = mag(r) * 16;
      prev_scaled = mean[j] ? m16 * (j + 1 < N ? mean[j + 1] : mean[j]) / mean[j] : m16;
      mean[j] = uint32_t(int64_t(mean[j]) + ((int64_t(m16) - int64_t(mean[j])) >> shift));
      if (mean[j] < 1) mean[j] = 1;
    }
    uint32_t a = activity_of(rv.data(), N);
    activity[e.v] = a;
    tr.add(a);
  }
  return cost.bits();
}

// Geometry-guided prediction: express x4 - x3 in the plane of the gate's
// processed triangle as a (x1 - x3) + b (x2 - x3) (least squares) and
// predict c4 = c3 + a (c1 - c3) + b (c2 - c3); parallelogram is a = b = 1.
double score_geometric(const std::vector<Event>& ev, const std::vector<int32_t>& C, uint32_t N,
                       const std::vector<float>& X, int mode, double* sq_out) {
  std::vector<IntModel> seed(N), gate(size_t(N) * 9);
  std::vector<uint32_t> activity(C.size() / std::max(N, 1u), 0);
  ActivityTracker tr;
  BitCost cost;
  std::vector<int32_t> r(N);
  double sq = 0;
  for (const Event& e : ev) {
    const int32_t* row = C.data() + size_t(e.v) * N;
    if (e.kind != 1) {
      const int32_t* rows[2] = {C.data() + size_t(e.a) * N, C.data() + size_t(e.b) * N};
      for (uint32_t j = 0; j < N; ++j) encode_int(cost, seed[j], int32_t(row[j] - seed_prediction(rows, e.n, j)));
      continue;
    }
    const float *x1 = &X[3 * e.a], *x2 = &X[3 * e.b], *x3 = &X[3 * e.c], *x4 = &X[3 * e.v];
    double e1[3], e2[3], d[3];
    for (int k = 0; k < 3; ++k) {
      e1[k] = double(x1[k]) - x3[k];
      e2[k] = double(x2[k]) - x3[k];
      d[k] = double(x4[k]) - x3[k];
    }
    double g11 = 0, g12 = 0, g22 = 0, b1 = 0, b2 = 0;
    for (int k = 0; k < 3; ++k) {
      g11 += e1[k] * e1[k]; g12 += e1[k] * e2[k]; g22 += e2[k] * e2[k];
      b1 += e1[k] * d[k]; b2 += e2[k] * d[k];
    }
    double det = g11 * g22 - g12 * g12;
    double a = 1, b = 1;
    if (mode > 0 && det > 1e-12 * g11 * g22) {
      a = (b1 * g22 - b2 * g12) / det;
      b = (b2 * g11 - b1 * g12) / det;
      if (mode == 2) { a = std::round(a * 16) / 16; b = std::round(b * 16) / 16; }
      a = std::max(-2.0, std::min(3.0, a));
      b = std::max(-2.0, std::min(3.0, b));
    }
    const int32_t *A = C.data() + size_t(e.a) * N, *B = C.data() + size_t(e.b) * N, *Cc = C.data() + size_t(e.c) * N;
    int act = tr.bucket(activity[e.a], activity[e.b], activity[e.c]);
    int32_t prev = 0;
    for (uint32_t j = 0; j < N; ++j) {
      double p = Cc[j] + a * (A[j] - Cc[j]) + b * (B[j] - Cc[j]);
      r[j] = int32_t(row[j] - std::floor(p + 0.5));
      sq += double(r[j]) * r[j];
      encode_int(cost, gate[size_t(j) * 9 + prev_bucket(prev) * 3 + act], r[j]);
      prev = r[j];
    }
    uint32_t act2 = activity_of(r.data(), N);
    activity[e.v] = act2;
    tr.add(act2);
  }
  if (sq_out) *sq_out = sq;
  return cost.bits();
}

double basis_bits(const CodedBasis& cb, uint32_t D, uint32_t N, int variant) {
  // Rebuild the integers from the decoded floats and their steps.
  BitCost cost;
  TemporalModels shared;
  for (uint32_t j = 0; j < N; ++j) {
    float step;
    std::memcpy(&step, &cb.basis_section[5 * j], 4);
    int order = cb.basis_section[5 * j + 4];
    std::vector<int32_t> v(D);
    for (uint32_t r = 0; r < D; ++r) v[r] = int32_t(std::lround(cb.basis[size_t(r) * N + j] / step));
    if (variant == 0) {
      TemporalModels m;
      encode_temporal(cost, m, v.data(), D, order);
    } else if (variant == 1) {
      encode_temporal(cost, shared, v.data(), D, order);
    } else if (variant == 3 || variant == 4) {
      // Shared models indexed by an expected magnitude: the channel's last
      // residual, the previous axis at this time, and a running mean.
      static std::vector<IntModel> models(24 * 2);
      static uint32_t mean = 16;
      if (j == 0) { models.assign(24 * 2, IntModel()); mean = 16; }
      int32_t last[3] = {0, 0, 0};
      int32_t prev_axis = 0;
      for (uint32_t i = 0; i < D; ++i) {
        int64_t x = v[i] - temporal_prediction(v.data(), i, order);
        uint64_t m1 = uint64_t(std::llabs(last[i % 3])) * 16, m2 = uint64_t(std::llabs(prev_axis)) * 16;
        uint64_t est = variant == 3 ? (2 * mean + m1 + m2) / 4 : (mean + 2 * m1 + m2) / 4;
        int b = 0;
        while (est >= 2 && b < 22) { est = (est * 181) >> 8; ++b; }
        encode_int(cost, models[b], int32_t(x));
        uint64_t a16 = uint64_t(std::llabs(x)) * 16;
        mean = uint32_t(int64_t(mean) + floor_div(int64_t(a16) - int64_t(mean), 16));
        if (mean < 1) mean = 1;
        last[i % 3] = int32_t(x);
        prev_axis = int32_t(x);
      }
    } else if (variant == 2) {
      // Order 3 prediction where it helps.
      OldTemporal m;
      int32_t last[3] = {0, 0, 0};
      for (uint32_t i = 0; i < D; ++i) {
        int64_t p = temporal_prediction(v.data(), i, order);
        if (order == 2 && i >= 9) p = 3 * int64_t(v[i - 3]) - 3 * int64_t(v[i - 6]) + v[i - 9];
        int64_t x = v[i] - p;
        encode_int(cost, m.ctx[temporal_context(last[i % 3])], int32_t(x));
        last[i % 3] = int32_t(x);
      }
    }
  }
  return cost.bits();
}

// DCT-II (orthonormal) per channel of each basis vector, quantised with the
// same step: rate and squared error against the time-domain coder.
void basis_dct(const Pca& pca, const CodedBasis& cb, uint32_t N, double q) {
  const uint32_t D = pca.dim, T = D / 3;
  BitCost cost_t, cost_d;
  double err_t = 0, err_d = 0;
  std::vector<IntModel> tm(24), dm(8 * 3);
  for (uint32_t j = 0; j < N; ++j) {
    float step;
    std::memcpy(&step, &cb.basis_section[5 * j], 4);
    std::vector<int32_t> vt(D);
    for (uint32_t r = 0; r < D; ++r) {
      double x = pca.vectors(r, j) * q;
      vt[r] = int32_t(std::lround(x / step));
      err_t += (x - vt[r] * double(step)) * (x - vt[r] * double(step)) * pca.values[j] / (q * q);
    }
    static TemporalModels m;
    if (j == 0) m = TemporalModels();
    encode_temporal(cost_t, m, vt.data(), D, cb.basis_section[5 * j + 4]);
    for (int a = 0; a < 3; ++a) {
      std::vector<double> x(T), c(T);
      for (uint32_t t = 0; t < T; ++t) x[t] = pca.vectors(3 * t + a, j) * q;
      for (uint32_t k = 0; k < T; ++k) {
        double sum = 0;
        for (uint32_t t = 0; t < T; ++t) sum += x[t] * std::cos(M_PI * k * (2 * t + 1) / (2.0 * T));
        c[k] = sum * std::sqrt((k == 0 ? 1.0 : 2.0) / T);
      }
      int32_t prev = 0;
      for (uint32_t k = 0; k < T; ++k) {
        int32_t qi = int32_t(std::lround(c[k] / step));
        err_d += (c[k] - qi * double(step)) * (c[k] - qi * double(step)) * pca.values[j] / (q * q);
        int band = std::min(7, bit_length(k));
        int pc = prev_bucket(prev);
        encode_int(cost_d, dm[size_t(band) * 3 + pc], qi);
        prev = qi;
      }
    }
  }
  std::printf("  basis time-domain %.0f bytes err %.4g | DCT %.0f bytes err %.4g\n", cost_t.bits() / 8, err_t,
              cost_d.bits() / 8, err_d);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: dmc_experiment FILE.glb N K\n");
    return 2;
  }
  gltf::Document doc;
  if (!gltf::load_document(argv[1], &doc).ok) return 1;
  std::vector<gltf::MorphFrames> frames;
  gltf::extract_frames(doc, &frames);
  MorphPrimitive m;
  m.vertex_count = frames[0].vertex_count;
  m.base = frames[0].base;
  m.targets = frames[0].targets;
  gltf::primitive_triangles(doc, doc.json["meshes"][0]["primitives"][0], m.vertex_count, &m.indices);
  Problem pr;
  set_up(m, 2, &pr);
  Pca pca = compute_pca(pr.disp.data(), pr.V, pr.T, 2);
  uint32_t N = uint32_t(std::atoi(argv[2]));
  int q8 = int(std::lround(std::atof(argv[3]) * 256));
  EncodeOptions o;
  Configuration cfg = configure(pr, pca, N, q8, o, nullptr, 0);
  Recorder rec{&cfg, m.base.data(), {}};
  std::vector<uint8_t> tri_done(pr.adj.triangle_count), known(pr.V);
  std::vector<uint32_t> queue(6 * size_t(pr.adj.triangle_count) + 1), wh(pr.V), wg(6 * size_t(pr.adj.triangle_count)),
      wn(6 * size_t(pr.adj.triangle_count));
  TraversalStorage st{tri_done.data(), known.data(), queue.data(), wh.data(), wg.data(), wn.data()};
  Traversal<Recorder> walk(pr.adj, st);
  walk.run(rec);

  const auto& C = cfg.features;
  double seed_bits = 0;
  struct V {
    const char* name;
    int nctx;
    CtxFn f;
  };
  auto mag = [](int32_t x) { return uint64_t(x < 0 ? -int64_t(x) : x); };
  std::vector<V> variants = {
      {"current prev3 x act3", 9, [](uint32_t, int32_t p, int32_t, int32_t, int32_t, int a) { return prev_bucket(p) * 3 + a; }},
      {"component only", 1, [](uint32_t, int32_t, int32_t, int32_t, int32_t, int) { return 0; }},
      {"prev3", 3, [](uint32_t, int32_t p, int32_t, int32_t, int32_t, int) { return prev_bucket(p); }},
      {"act3", 3, [](uint32_t, int32_t, int32_t, int32_t, int32_t, int a) { return a; }},
      {"nb4(sum|r_j| at v1..v3)", 4, [&](uint32_t, int32_t, int32_t a, int32_t b, int32_t c, int) { return bucket4(mag(a) + mag(b) + mag(c)); }},
      {"prev3 x nb4", 12, [&](uint32_t, int32_t p, int32_t a, int32_t b, int32_t c, int) { return prev_bucket(p) * 4 + bucket4(mag(a) + mag(b) + mag(c)); }},
      {"prev3 x nb4 x act3", 36, [&](uint32_t, int32_t p, int32_t a, int32_t b, int32_t c, int ac) { return (prev_bucket(p) * 4 + bucket4(mag(a) + mag(b) + mag(c))) * 3 + ac; }},
      {"log(2|prev|+nb) 6", 6, [&](uint32_t, int32_t p, int32_t a, int32_t b, int32_t c, int) { return bucket_log(2 * mag(p) + mag(a) + mag(b) + mag(c), 5); }},
      {"log(2|prev|+nb) 6 x act3", 18, [&](uint32_t, int32_t p, int32_t a, int32_t b, int32_t c, int ac) { return bucket_log(2 * mag(p) + mag(a) + mag(b) + mag(c), 5) * 3 + ac; }},
      {"log(4|prev|+nb) 8 x act3", 24, [&](uint32_t, int32_t p, int32_t a, int32_t b, int32_t c, int ac) { return bucket_log(4 * mag(p) + mag(a) + mag(b) + mag(c), 7) * 3 + ac; }},
  };
  std::printf("N=%u k=%.2f vertices=%u events=%zu\n", N, q8 / 256.0, pr.V, rec.events.size());
  double base = 0;
  for (const auto& v : variants) {
    double bits = score(rec.events, C, N, v.nctx, v.f, &seed_bits);
    if (base == 0) base = bits;
    std::printf("  %-28s %9.0f bytes  %+.2f%%  (seeds %.0f bytes)\n", v.name, bits / 8, 100 * (bits / base - 1), seed_bits / 8);
  }
  for (int mode = 0; mode < 3; ++mode) {
    double sq;
    double bits = score_geometric(rec.events, C, N, m.base, mode, &sq);
    std::printf("  geometric mode %d %9.0f bytes %+.2f%%  sum r^2 %.4g\n", mode, bits / 8, 100 * (bits / base - 1), sq);
  }
  struct S { int wm, wn, wp, shift, groups; };
  for (int extra = 2; extra < 7; ++extra)
  for (S v : {S{1, 2, 1, 4, 3}}) {
    double bits = score_shared(rec.events, C, N, v.wm, v.wn, v.wp, v.shift, v.groups, extra);
    std::printf("  shared wm=%d wn=%d wp=%d shift=%d groups=%d extra=%d %9.0f bytes  %+.2f%%\n", v.wm, v.wn, v.wp, v.shift, v.groups,
                extra, bits / 8, 100 * (bits / base - 1));
  }
  basis_dct(pca, cfg.basis, N, q_of(pr, q8));
  for (int bv = 0; bv < 5; ++bv)
    std::printf("  basis variant %d: %.0f bytes\n", bv, basis_bits(cfg.basis, pca.dim, N, bv) / 8);
  return 0;
}
