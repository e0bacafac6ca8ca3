#include "compare.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

namespace dmc {
namespace gltf {

namespace {

// World-space positions of one primitive's frames, computed on demand:
// materialising F x V x 3 doubles of two large animations would take more
// memory than the files themselves.
struct World {
  const MorphFrames& f;
  void at(uint32_t k, uint32_t v, double out[3]) const {
    const uint32_t V = f.vertex_count;
    double p[3];
    for (int a = 0; a < 3; ++a)
      p[a] = double(f.base[3 * v + a]) + (k ? double(f.targets[(size_t(k - 1) * V + v) * 3 + a]) : 0.0);
    const double* m = f.transform;
    for (int r = 0; r < 3; ++r) out[r] = m[r] * p[0] + m[4 + r] * p[1] + m[8 + r] * p[2] + m[12 + r];
  }
};

// The frames matching looks at: all of them for short animations, else a
// spread that includes the base and the last frame. The exact error of the
// chosen pairs is then taken over every frame.
std::vector<uint32_t> key_frames(uint32_t F) {
  constexpr uint32_t kKeys = 32;
  std::vector<uint32_t> keys;
  if (F <= kKeys) {
    for (uint32_t k = 0; k < F; ++k) keys.push_back(k);
  } else {
    for (uint32_t i = 0; i < kKeys; ++i) keys.push_back(uint32_t((uint64_t(F - 1) * i) / (kKeys - 1)));
  }
  return keys;
}

// Vertex-major key trajectories, V x K x 3.
std::vector<double> key_trajectories(const World& w, const std::vector<uint32_t>& keys) {
  const uint32_t V = w.f.vertex_count, K = uint32_t(keys.size());
  std::vector<double> out(size_t(V) * K * 3);
  for (uint32_t i = 0; i < K; ++i)
    for (uint32_t v = 0; v < V; ++v) w.at(keys[i], v, &out[(size_t(v) * K + i) * 3]);
  return out;
}

// Uniform grid over the base-frame positions of one mesh, searched by key
// trajectory.
class Grid {
 public:
  Grid(const std::vector<double>& traj, uint32_t V, uint32_t K) : traj_(traj), V_(V), K_(K) {
    double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
    for (uint32_t v = 0; v < V; ++v)
      for (int a = 0; a < 3; ++a) {
        lo[a] = std::min(lo[a], base(v)[a]);
        hi[a] = std::max(hi[a], base(v)[a]);
      }
    double diag = 0;
    for (int a = 0; a < 3; ++a) {
      lo_[a] = lo[a];
      diag = std::max(diag, hi[a] - lo[a]);
    }
    cell_ = std::max(diag / std::max(1.0, std::cbrt(double(V))), 1e-12);
    for (uint32_t v = 0; v < V; ++v) cells_[key(base(v))].push_back(v);
  }

  // The vertex whose key trajectory is closest to |t| (K x 3), among those
  // near it in the base frame, widening the search until one is found.
  uint32_t nearest(const double* t) const {
    int64_t c[3];
    for (int a = 0; a < 3; ++a) c[a] = int64_t(std::floor((t[a] - lo_[a]) / cell_));
    double best = std::numeric_limits<double>::infinity();
    uint32_t best_v = UINT32_MAX;
    auto consider = [&](uint32_t v) {
      const double* u = &traj_[size_t(v) * K_ * 3];
      double e = 0;
      for (uint32_t i = 0; i < 3 * K_ && e < best; ++i) {
        double d = u[i] - t[i];
        e += d * d;
      }
      if (e < best) {
        best = e;
        best_v = v;
      }
    };
    for (int r = 1; r <= 64 && best_v == UINT32_MAX; r *= 2)
      for (int64_t x = c[0] - r; x <= c[0] + r; ++x)
        for (int64_t y = c[1] - r; y <= c[1] + r; ++y)
          for (int64_t z = c[2] - r; z <= c[2] + r; ++z) {
            auto it = cells_.find(pack(x, y, z));
            if (it == cells_.end()) continue;
            for (uint32_t v : it->second) consider(v);
          }
    if (best_v == UINT32_MAX)  // far outside the mesh: scan everything
      for (uint32_t v = 0; v < V_; ++v) consider(v);
    return best_v;
  }

 private:
  const double* base(uint32_t v) const { return &traj_[size_t(v) * K_ * 3]; }
  static uint64_t pack(int64_t x, int64_t y, int64_t z) {
    return (uint64_t(x & 0x1FFFFF) << 42) | (uint64_t(y & 0x1FFFFF) << 21) | uint64_t(z & 0x1FFFFF);
  }
  uint64_t key(const double* p) const {
    return pack(int64_t(std::floor((p[0] - lo_[0]) / cell_)), int64_t(std::floor((p[1] - lo_[1]) / cell_)),
                int64_t(std::floor((p[2] - lo_[2]) / cell_)));
  }
  const std::vector<double>& traj_;
  uint32_t V_, K_;
  double lo_[3];
  double cell_;
  std::unordered_map<uint64_t, std::vector<uint32_t>> cells_;
};

// Squared error over every frame of each pair (a[i], b[i]), frame by frame
// so that each frame's data is read while it is in cache; the largest
// single-frame squared distance goes to |max_sq|.
std::vector<double> pair_errors(const World& wa, const World& wb, const std::vector<uint32_t>& a,
                                const std::vector<uint32_t>& b, uint32_t F, double* max_sq) {
  std::vector<double> e(a.size(), 0.0);
  for (uint32_t k = 0; k < F; ++k)
    for (size_t i = 0; i < a.size(); ++i) {
      double p[3], q[3], d2 = 0;
      wa.at(k, a[i], p);
      wb.at(k, b[i], q);
      for (int c = 0; c < 3; ++c) d2 += (p[c] - q[c]) * (p[c] - q[c]);
      e[i] += d2;
      *max_sq = std::max(*max_sq, d2);
    }
  return e;
}

// Adds the error of |cand| against |orig| to |out|.
void compare_one(const MorphFrames& orig, const MorphFrames& cand, Comparison* out) {
  const uint32_t Vo = orig.vertex_count, Vc = cand.vertex_count, F = orig.target_count + 1;
  const World wo{orig}, wc{cand};
  std::vector<uint32_t> all(Vo);
  for (uint32_t v = 0; v < Vo; ++v) all[v] = v;

  // Eq. 16's denominator over the original vertices that count.
  auto energy = [&](const std::vector<uint8_t>& counts) {
    double den = 0;
    for (uint32_t k = 0; k < F; ++k) {
      double mean[3] = {0, 0, 0}, sq[3] = {0, 0, 0};
      uint32_t n = 0;
      for (uint32_t v = 0; v < Vo; ++v) {
        if (!counts[v]) continue;
        ++n;
        double x[3];
        wo.at(k, v, x);
        for (int a = 0; a < 3; ++a) {
          mean[a] += x[a];
          sq[a] += x[a] * x[a];
        }
      }
      if (n)
        for (int a = 0; a < 3; ++a) den += sq[a] - mean[a] * mean[a] / n;
    }
    return den;
  };
  std::vector<uint8_t> counts(Vo, 1);
  double max_sq = 0;
  std::vector<double> err;
  bool matched = Vo != Vc;
  if (!matched) {
    err = pair_errors(wo, wc, all, all, F, &max_sq);
    double num = 0;
    for (double x : err) num += x;
    double den = energy(counts);
    // Reordered, split or dropped vertices: match by trajectory, unless the
    // identity pairing is already as good as a match could be.
    matched = (den > 0 ? 100 * std::sqrt(num / den) : 0.0) > 1.0;
  }
  if (matched) {
    out->reordered = true;
    max_sq = 0;
    const std::vector<uint32_t> keys = key_frames(F);
    const uint32_t K = uint32_t(keys.size());
    std::vector<double> ko = key_trajectories(wo, keys), kc = key_trajectories(wc, keys);
    // Each candidate vertex against its closest original.
    std::vector<uint32_t> co, cc;
    {
      Grid grid(ko, Vo, K);
      for (uint32_t c = 0; c < Vc; ++c) {
        uint32_t o = grid.nearest(&kc[size_t(c) * K * 3]);
        if (o == UINT32_MAX) continue;
        co.push_back(o);
        cc.push_back(c);
      }
    }
    std::vector<double> e = pair_errors(wo, wc, co, cc, F, &max_sq);
    err.assign(Vo, std::numeric_limits<double>::infinity());
    for (size_t i = 0; i < co.size(); ++i) err[co[i]] = std::min(err[co[i]], e[i]);
    // Original vertices no candidate landed on: those a viewer draws get the
    // error of their closest candidate; unreferenced ones are not drawn.
    std::vector<uint8_t> referenced(Vo, orig.triangles.empty() ? 1 : 0);
    for (uint32_t i : orig.triangles) referenced[i] = 1;
    std::vector<uint32_t> lo, lc;
    {
      Grid cgrid(kc, Vc, K);
      for (uint32_t o = 0; o < Vo; ++o) {
        if (std::isfinite(err[o])) continue;
        if (!referenced[o]) {
          counts[o] = 0;
          continue;
        }
        uint32_t c = cgrid.nearest(&ko[size_t(o) * K * 3]);
        if (c == UINT32_MAX) continue;
        lo.push_back(o);
        lc.push_back(c);
      }
    }
    double unused = 0;
    std::vector<double> e2 = pair_errors(wo, wc, lo, lc, F, &unused);
    for (size_t i = 0; i < lo.size(); ++i) err[lo[i]] = e2[i];
  }
  FrameError fe;
  fe.energy_sq = energy(counts);
  uint32_t counted = 0;
  for (uint32_t v = 0; v < Vo; ++v) {
    if (!counts[v]) continue;
    ++counted;
    fe.err_sq += err[v];
  }
  fe.max_error = std::sqrt(max_sq);
  out->error.add(fe);
  out->vertices += counted;
  out->frames = std::max(out->frames, F);
  out->vertex_frames += uint64_t(Vo) * F;
  ++out->primitives;
}

}  // namespace

Status compare_frames(const std::vector<MorphFrames>& orig, const std::vector<MorphFrames>& cand, Comparison* out) {
  *out = Comparison();
  if (orig.empty()) return Status::Error("the original has no primitive with POSITION morph targets");
  for (size_t i = 0; i < orig.size(); ++i) {
    const MorphFrames& o = orig[i];
    const MorphFrames* c = nullptr;
    for (const MorphFrames& x : cand)
      if (x.mesh == o.mesh && x.primitive == o.primitive) c = &x;
    // Tools that renumber meshes keep the order of the morph primitives.
    if ((!c || c->target_count != o.target_count) && i < cand.size() && cand[i].target_count == o.target_count)
      c = &cand[i];
    std::string w = where(o.mesh, o.primitive);
    if (!c) return Status::Error(w + ": the candidate has no matching morph primitive");
    if (c->target_count != o.target_count)
      return Status::Error(w + ": the candidate has " + std::to_string(c->target_count) + " targets, the original " +
                           std::to_string(o.target_count));
    compare_one(o, *c, out);
  }
  return Status::Ok();
}

}  // namespace gltf
}  // namespace dmc
