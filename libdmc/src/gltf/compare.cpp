#include "compare.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

namespace dmc {
namespace gltf {

namespace {

// Frames in world space, F x V x 3, frame 0 the base.
std::vector<double> world_frames(const MorphFrames& f) {
  const uint32_t V = f.vertex_count, F = f.target_count + 1;
  std::vector<double> out(size_t(F) * V * 3);
  const double* m = f.transform;
  for (uint32_t k = 0; k < F; ++k)
    for (uint32_t v = 0; v < V; ++v) {
      double p[3];
      for (int a = 0; a < 3; ++a)
        p[a] = double(f.base[3 * v + a]) + (k ? double(f.targets[(size_t(k - 1) * V + v) * 3 + a]) : 0.0);
      for (int r = 0; r < 3; ++r)
        out[(size_t(k) * V + v) * 3 + r] = m[r] * p[0] + m[4 + r] * p[1] + m[8 + r] * p[2] + m[12 + r];
    }
  return out;
}

// Uniform grid over the base-frame positions of one mesh.
class Grid {
 public:
  Grid(const std::vector<double>& frames, uint32_t V) : frames_(frames), V_(V) {
    double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
    for (uint32_t v = 0; v < V; ++v)
      for (int a = 0; a < 3; ++a) {
        lo[a] = std::min(lo[a], frames[3 * v + a]);
        hi[a] = std::max(hi[a], frames[3 * v + a]);
      }
    double diag = 0;
    for (int a = 0; a < 3; ++a) {
      lo_[a] = lo[a];
      diag = std::max(diag, hi[a] - lo[a]);
    }
    cell_ = std::max(diag / std::max(1.0, std::cbrt(double(V))), 1e-12);
    for (uint32_t v = 0; v < V; ++v) cells_[key(frames[3 * v], frames[3 * v + 1], frames[3 * v + 2])].push_back(v);
  }

  // The vertex whose trajectory is closest to |traj| (F x 3, world), among
  // those near it in the base frame, widening the search until one is found.
  uint32_t nearest(const double* traj, uint32_t F, double* err_sq) const {
    int64_t c[3];
    for (int a = 0; a < 3; ++a) c[a] = int64_t(std::floor((traj[a] - lo_[a]) / cell_));
    double best = std::numeric_limits<double>::infinity();
    uint32_t best_v = UINT32_MAX;
    for (int r = 1; r <= 64 && best_v == UINT32_MAX; r *= 2)
      for (int64_t x = c[0] - r; x <= c[0] + r; ++x)
        for (int64_t y = c[1] - r; y <= c[1] + r; ++y)
          for (int64_t z = c[2] - r; z <= c[2] + r; ++z) {
            auto it = cells_.find(pack(x, y, z));
            if (it == cells_.end()) continue;
            for (uint32_t v : it->second) {
              double e = 0;
              for (uint32_t k = 0; k < F && e < best; ++k)
                for (int a = 0; a < 3; ++a) {
                  double d = frames_[(size_t(k) * V_ + v) * 3 + a] - traj[3 * k + a];
                  e += d * d;
                }
              if (e < best) {
                best = e;
                best_v = v;
              }
            }
          }
    if (best_v == UINT32_MAX) {  // far outside the mesh: scan everything
      for (uint32_t v = 0; v < V_; ++v) {
        double e = 0;
        for (uint32_t k = 0; k < F; ++k)
          for (int a = 0; a < 3; ++a) {
            double d = frames_[(size_t(k) * V_ + v) * 3 + a] - traj[3 * k + a];
            e += d * d;
          }
        if (e < best) {
          best = e;
          best_v = v;
        }
      }
    }
    *err_sq = best;
    return best_v;
  }

 private:
  static uint64_t pack(int64_t x, int64_t y, int64_t z) {
    return (uint64_t(x & 0x1FFFFF) << 42) | (uint64_t(y & 0x1FFFFF) << 21) | uint64_t(z & 0x1FFFFF);
  }
  uint64_t key(double x, double y, double z) const {
    return pack(int64_t(std::floor((x - lo_[0]) / cell_)), int64_t(std::floor((y - lo_[1]) / cell_)),
                int64_t(std::floor((z - lo_[2]) / cell_)));
  }
  const std::vector<double>& frames_;
  uint32_t V_;
  double lo_[3];
  double cell_;
  std::unordered_map<uint64_t, std::vector<uint32_t>> cells_;
};

std::vector<double> trajectory(const std::vector<double>& frames, uint32_t V, uint32_t F, uint32_t v) {
  std::vector<double> t(size_t(F) * 3);
  for (uint32_t k = 0; k < F; ++k)
    for (int a = 0; a < 3; ++a) t[3 * k + a] = frames[(size_t(k) * V + v) * 3 + a];
  return t;
}

// Adds the error of |cand| against |orig| to |out|.
void compare_one(const MorphFrames& orig, const MorphFrames& cand, Comparison* out) {
  const uint32_t Vo = orig.vertex_count, Vc = cand.vertex_count, F = orig.target_count + 1;
  std::vector<double> fo = world_frames(orig), fc = world_frames(cand);
  // Per original vertex, the squared error of its best-matching candidate.
  std::vector<double> err(Vo, std::numeric_limits<double>::infinity());
  bool identity = Vo == Vc;
  if (identity) {
    for (uint32_t v = 0; v < Vo; ++v) {
      double e = 0;
      for (size_t i = 0; i < size_t(F); ++i)
        for (int a = 0; a < 3; ++a) {
          double d = fo[(i * Vo + v) * 3 + a] - fc[(i * Vc + v) * 3 + a];
          e += d * d;
        }
      err[v] = e;
    }
  }
  // Reordered, split or dropped vertices: match by trajectory, unless the
  // identity pairing is already as good as a match could be.
  auto kg_of = [&](const std::vector<double>& e) {
    double num = 0, den = 0;
    for (uint32_t k = 0; k < F; ++k) {
      double mean[3] = {0, 0, 0}, sq[3] = {0, 0, 0};
      for (uint32_t v = 0; v < Vo; ++v)
        for (int a = 0; a < 3; ++a) {
          double x = fo[(size_t(k) * Vo + v) * 3 + a];
          mean[a] += x;
          sq[a] += x * x;
        }
      for (int a = 0; a < 3; ++a) den += sq[a] - mean[a] * mean[a] / Vo;
    }
    for (double x : e) num += x;
    return den > 0 ? 100 * std::sqrt(num / den) : 0.0;
  };
  bool matched = !identity || kg_of(err) > 1.0;
  if (matched) {
    out->reordered = true;
    std::fill(err.begin(), err.end(), std::numeric_limits<double>::infinity());
    Grid grid(fo, Vo);
    for (uint32_t c = 0; c < Vc; ++c) {
      double e;
      std::vector<double> t = trajectory(fc, Vc, F, c);
      uint32_t o = grid.nearest(t.data(), F, &e);
      if (o != UINT32_MAX) err[o] = std::min(err[o], e);
    }
    // Original vertices no candidate landed on: those a viewer draws get the
    // error of their closest candidate; unreferenced ones are not drawn.
    std::vector<uint8_t> referenced(Vo, orig.triangles.empty() ? 1 : 0);
    for (uint32_t i : orig.triangles) referenced[i] = 1;
    Grid cgrid(fc, Vc);
    for (uint32_t o = 0; o < Vo; ++o) {
      if (std::isfinite(err[o])) continue;
      if (!referenced[o]) {
        err[o] = -1;  // excluded
        continue;
      }
      std::vector<double> t = trajectory(fo, Vo, F, o);
      cgrid.nearest(t.data(), F, &err[o]);
    }
  }
  // KG over the original vertices that count.
  FrameError fe;
  uint32_t counted = 0;
  for (uint32_t k = 0; k < F; ++k) {
    double mean[3] = {0, 0, 0}, sq[3] = {0, 0, 0};
    uint32_t n = 0;
    for (uint32_t v = 0; v < Vo; ++v) {
      if (err[v] < 0) continue;
      ++n;
      for (int a = 0; a < 3; ++a) {
        double x = fo[(size_t(k) * Vo + v) * 3 + a];
        mean[a] += x;
        sq[a] += x * x;
      }
    }
    if (n)
      for (int a = 0; a < 3; ++a) fe.energy_sq += sq[a] - mean[a] * mean[a] / n;
  }
  for (uint32_t v = 0; v < Vo; ++v) {
    if (err[v] < 0) continue;
    ++counted;
    fe.err_sq += err[v];
  }
  // The largest distance of a vertex in a single frame.
  double mx = 0;
  if (!matched) {
    for (uint32_t k = 0; k < F; ++k)
      for (uint32_t v = 0; v < Vo; ++v) {
        double d2 = 0;
        for (int a = 0; a < 3; ++a) {
          double d = fo[(size_t(k) * Vo + v) * 3 + a] - fc[(size_t(k) * Vc + v) * 3 + a];
          d2 += d * d;
        }
        mx = std::max(mx, d2);
      }
  } else {
    Grid grid(fo, Vo);
    for (uint32_t c = 0; c < Vc; ++c) {
      double e;
      std::vector<double> t = trajectory(fc, Vc, F, c);
      uint32_t o = grid.nearest(t.data(), F, &e);
      for (uint32_t k = 0; k < F; ++k) {
        double d2 = 0;
        for (int a = 0; a < 3; ++a) {
          double d = fo[(size_t(k) * Vo + o) * 3 + a] - t[3 * k + a];
          d2 += d * d;
        }
        mx = std::max(mx, d2);
      }
    }
  }
  fe.max_error = std::sqrt(mx);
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
