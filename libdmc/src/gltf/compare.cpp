#include "compare.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>

#include "accessor.h"

namespace dmc {
namespace gltf {

double TargetError::max_relative() const {
  return max_displacement > 0 ? max / max_displacement : std::numeric_limits<double>::quiet_NaN();
}

int PrimitiveComparison::worst_target() const {
  int w = -1;
  for (size_t t = 0; t < targets.size(); ++t)
    if (targets[t].max_displacement > 0 && (w < 0 || targets[t].max_relative() > targets[size_t(w)].max_relative()))
      w = int(t);
  return w;
}

int Comparison::worst_primitive() const {
  int w = -1;
  double worst = -1;
  for (size_t i = 0; i < per_primitive.size(); ++i) {
    int t = per_primitive[i].worst_target();
    if (t >= 0 && per_primitive[i].targets[size_t(t)].max_relative() > worst) {
      worst = per_primitive[i].targets[size_t(t)].max_relative();
      w = int(i);
    }
  }
  return w;
}

namespace {

using Mat4 = std::array<double, 16>;  // column-major, affine

Mat4 identity() { return {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}; }

Mat4 mul(const Mat4& a, const Mat4& b) {
  Mat4 out{};
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r)
      for (int k = 0; k < 4; ++k) out[size_t(c * 4 + r)] += a[size_t(k * 4 + r)] * b[size_t(c * 4 + k)];
  return out;
}

bool invert_affine(const Mat4& m, Mat4* out) {
  auto a = [&](int r, int c) { return m[size_t(c * 4 + r)]; };
  double det = a(0, 0) * (a(1, 1) * a(2, 2) - a(1, 2) * a(2, 1)) - a(0, 1) * (a(1, 0) * a(2, 2) - a(1, 2) * a(2, 0)) +
               a(0, 2) * (a(1, 0) * a(2, 1) - a(1, 1) * a(2, 0));
  if (!std::isfinite(det) || std::fabs(det) < 1e-300) return false;
  Mat4& o = *out;
  o = identity();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      int r1 = (c + 1) % 3, r2 = (c + 2) % 3, c1 = (r + 1) % 3, c2 = (r + 2) % 3;
      o[size_t(c * 4 + r)] = (a(r1, c1) * a(r2, c2) - a(r1, c2) * a(r2, c1)) / det;
    }
  for (int r = 0; r < 3; ++r)
    o[size_t(12 + r)] = -(o[size_t(r)] * m[12] + o[size_t(4 + r)] * m[13] + o[size_t(8 + r)] * m[14]);
  return true;
}

void apply(const Mat4& m, const double p[3], double out[3]) {
  for (int r = 0; r < 3; ++r) out[r] = m[size_t(r)] * p[0] + m[size_t(4 + r)] * p[1] + m[size_t(8 + r)] * p[2] + m[size_t(12 + r)];
}

// One primitive's frames, with what places it in the space both files share
// and what names it.
struct Placed {
  const MorphFrames* f = nullptr;
  Mat4 frame = identity();  // POSITION units -> shared space
  std::string node_name, mesh_name;
  std::vector<std::string> target_names;
  int ordinal = 0;  // among the file's morph primitives

  // Frame |k| (0 the base) of vertex |v|, in POSITION units.
  void position(uint32_t k, uint32_t v, double out[3]) const {
    const uint32_t V = f->vertex_count;
    for (int a = 0; a < 3; ++a)
      out[a] = double(f->base[3 * v + a]) + (k ? double(f->targets[(size_t(k - 1) * V + v) * 3 + a]) : 0.0);
  }
  void shared(uint32_t k, uint32_t v, double out[3]) const {
    double p[3];
    position(k, v, p);
    apply(frame, p, out);
  }
};

// The frames matching looks at: all of them for short animations, else a
// spread that starts with the base (the grid below relies on it) and ends
// with the last frame. Errors are then taken over every frame.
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

// Key trajectory of one vertex in the shared space, K x 3 floats (floats:
// a million-vertex animation's keys must fit in memory).
void key_trajectory(const Placed& p, const std::vector<uint32_t>& keys, uint32_t v, float* out) {
  for (size_t i = 0; i < keys.size(); ++i) {
    double x[3];
    p.shared(keys[i], v, x);
    for (int a = 0; a < 3; ++a) out[i * 3 + a] = float(x[a]);
  }
}

// Closest key trajectory among a candidate's vertices. A uniform grid over
// the base positions (the first key) bounds the search: the squared
// trajectory distance is at least the squared base distance, so cells
// farther than the best distance so far cannot hold a better vertex.
class Matcher {
 public:
  Matcher(const Placed& c, const std::vector<uint32_t>& keys) : K_(uint32_t(keys.size())) {
    const uint32_t V = c.f->vertex_count;
    traj_.resize(size_t(V) * K_ * 3);
    for (uint32_t v = 0; v < V; ++v) key_trajectory(c, keys, v, &traj_[size_t(v) * K_ * 3]);
    build_grid(V);
  }

  // The candidate vertex closest to |q| (K x 3), UINT32_MAX if there is none.
  uint32_t nearest(const float* q, double* best_sq) const {
    int64_t c[3], reach = 0;
    for (int a = 0; a < 3; ++a) {
      c[a] = coord(a, double(q[a]));
      reach = std::max(reach, std::max(c[a], n_[a] - 1 - c[a]));
    }
    double best = std::numeric_limits<double>::infinity();
    uint32_t best_v = UINT32_MAX;
    for (int64_t r = 0; r <= reach; ++r) {
      visit_shell(c, r, q, &best, &best_v);
      double bound = double(r) * cell_;
      if (best_v != UINT32_MAX && bound * bound >= best) break;
    }
    *best_sq = best;
    return best_v;
  }

 private:
  void build_grid(uint32_t V) {
    double hi[3];
    for (int a = 0; a < 3; ++a) {
      lo_[a] = std::numeric_limits<double>::infinity();
      hi[a] = -lo_[a];
    }
    for (uint32_t v = 0; v < V; ++v)
      for (int a = 0; a < 3; ++a)
        if (std::isfinite(base(v)[a])) {
          lo_[a] = std::min(lo_[a], double(base(v)[a]));
          hi[a] = std::max(hi[a], double(base(v)[a]));
        }
    double ext = 0;
    for (int a = 0; a < 3; ++a) {
      if (!(lo_[a] <= hi[a]) || !std::isfinite(hi[a] - lo_[a])) lo_[a] = hi[a] = 0;
      ext = std::max(ext, hi[a] - lo_[a]);
    }
    // The smallest cell that keeps the cell count near V, so that flat or
    // thin meshes get as fine a grid as round ones.
    double a_lo = ext > 0 ? ext * 1e-6 : 1.0, a_hi = ext > 0 ? ext : 1.0;
    auto cells = [&](double s) {
      double n = 1;
      for (int a = 0; a < 3; ++a) n *= std::floor((hi[a] - lo_[a]) / s) + 1;
      return n;
    };
    for (int i = 0; i < 60; ++i) {
      double mid = std::sqrt(a_lo * a_hi);
      (cells(mid) > std::max(1.0, double(V)) ? a_lo : a_hi) = mid;
    }
    cell_ = a_hi;
    for (int a = 0; a < 3; ++a) n_[a] = int64_t(std::floor((hi[a] - lo_[a]) / cell_)) + 1;
    start_.assign(size_t(n_[0] * n_[1] * n_[2]) + 1, 0);
    std::vector<size_t> of(V);
    for (uint32_t v = 0; v < V; ++v) ++start_[(of[v] = cell_of(base(v))) + 1];
    for (size_t i = 1; i < start_.size(); ++i) start_[i] += start_[i - 1];
    items_.resize(V);
    std::vector<uint32_t> fill(start_.begin(), start_.end() - 1);
    for (uint32_t v = 0; v < V; ++v) items_[fill[of[v]]++] = v;
  }

  // Grid coordinate along |a|, clamped to the grid (non-finite values to its
  // first cell: their distances are never smaller than a finite best).
  int64_t coord(int a, double x) const {
    double c = std::floor((x - lo_[a]) / cell_);
    return std::isfinite(c) ? int64_t(std::min(std::max(c, 0.0), double(n_[a] - 1))) : 0;
  }

  size_t cell_of(const float* p) const {
    int64_t c[3];
    for (int a = 0; a < 3; ++a) c[a] = coord(a, double(p[a]));
    return size_t((c[2] * n_[1] + c[1]) * n_[0] + c[0]);
  }

  // The cells at Chebyshev distance |r| from cell |c|.
  void visit_shell(const int64_t c[3], int64_t r, const float* q, double* best, uint32_t* best_v) const {
    auto clip = [&](int a, int64_t d) { return c[a] + d >= 0 && c[a] + d < n_[a]; };
    for (int64_t dx = -r; dx <= r; ++dx) {
      if (!clip(0, dx)) continue;
      for (int64_t dy = -r; dy <= r; ++dy) {
        if (!clip(1, dy)) continue;
        bool rim = dx == -r || dx == r || dy == -r || dy == r;
        for (int64_t dz = -r; dz <= r; dz += (rim || r == 0) ? 1 : 2 * r) {
          if (!clip(2, dz)) continue;
          size_t cell = size_t(((c[2] + dz) * n_[1] + (c[1] + dy)) * n_[0] + (c[0] + dx));
          for (uint32_t i = start_[cell]; i < start_[cell + 1]; ++i) consider(items_[i], q, best, best_v);
        }
      }
    }
  }

  void consider(uint32_t v, const float* q, double* best, uint32_t* best_v) const {
    const float* u = &traj_[size_t(v) * K_ * 3];
    double e = 0;
    for (uint32_t i = 0; i < 3 * K_ && e < *best; ++i) {
      double d = double(u[i]) - double(q[i]);
      e += d * d;
    }
    if (e < *best) {
      *best = e;
      *best_v = v;
    }
  }

  const float* base(uint32_t v) const { return &traj_[size_t(v) * K_ * 3]; }

  uint32_t K_;
  std::vector<float> traj_;  // V x K x 3
  double lo_[3] = {0, 0, 0}, cell_ = 1;
  int64_t n_[3] = {1, 1, 1};
  std::vector<uint32_t> start_, items_;
};

// Original vertices a viewer draws; the others do not count.
std::vector<uint8_t> referenced(const MorphFrames& f) {
  std::vector<uint8_t> r(f.vertex_count, f.triangles.empty() ? 1 : 0);
  for (uint32_t i : f.triangles)
    if (i < f.vertex_count) r[i] = 1;
  return r;
}

// Same vertex count and the same triangles: the candidate kept the vertex
// order, and index pairing is the true correspondence.
bool same_layout(const MorphFrames& a, const MorphFrames& b) {
  if (a.vertex_count != b.vertex_count || a.triangles.size() != b.triangles.size()) return false;
  if (a.triangles == b.triangles) return true;
  auto canonical = [](const std::vector<uint32_t>& t) {
    std::vector<std::array<uint32_t, 3>> out;
    for (size_t i = 0; i + 2 < t.size(); i += 3) {
      std::array<uint32_t, 3> x = {t[i], t[i + 1], t[i + 2]};
      std::rotate(x.begin(), std::min_element(x.begin(), x.end()), x.end());
      out.push_back(x);
    }
    std::sort(out.begin(), out.end());
    return out;
  };
  return canonical(a.triangles) == canonical(b.triangles);
}

// For each drawn original vertex, its candidate vertex (UINT32_MAX for the
// others).
std::vector<uint32_t> pair_vertices(const Placed& o, const Placed& c, const Matcher& m,
                                    const std::vector<uint32_t>& keys, bool* reordered, bool* unmatched) {
  const uint32_t V = o.f->vertex_count;
  std::vector<uint8_t> drawn = referenced(*o.f);
  std::vector<uint32_t> pair(V, UINT32_MAX);
  const bool by_index = same_layout(*o.f, *c.f);
  std::vector<float> q(keys.size() * 3);
  *reordered = !by_index;
  for (uint32_t v = 0; v < V; ++v) {
    if (!drawn[v]) continue;
    if (by_index) {
      pair[v] = v;
      continue;
    }
    key_trajectory(o, keys, v, q.data());
    double d;
    pair[v] = m.nearest(q.data(), &d);
    *unmatched = *unmatched || pair[v] == UINT32_MAX;
  }
  return pair;
}

// Errors of the paired vertices, frame by frame so that each frame's data
// is read while it is in cache; positions in the original's POSITION units.
PrimitiveComparison measure(const Placed& o, const Placed& c, const Mat4& to_units, const std::vector<uint32_t>& pair) {
  const MorphFrames& fo = *o.f;
  const uint32_t V = fo.vertex_count, F = fo.target_count + 1;
  PrimitiveComparison pc;
  pc.mesh = fo.mesh;
  pc.primitive = fo.primitive;
  pc.candidate_mesh = c.f->mesh;
  pc.candidate_primitive = c.f->primitive;
  pc.name = o.mesh_name;
  pc.frames = F;
  pc.targets.resize(fo.target_count);
  std::vector<double> base_err(size_t(V) * 3, 0.0);
  uint32_t n = 0;
  for (uint32_t v = 0; v < V; ++v) n += pair[v] != UINT32_MAX;
  pc.vertices = n;
  double max_sq = 0, base_sq = 0;
  for (uint32_t k = 0; k < F; ++k) {
    double mean[3] = {0, 0, 0}, sq[3] = {0, 0, 0}, disp_sq = 0, disp_max = 0, frame_max = 0, motion = 0;
    for (uint32_t v = 0; v < V; ++v) {
      if (pair[v] == UINT32_MAX) continue;
      double p[3], q0[3], q[3], e[3], e2 = 0, d2 = 0, m2 = 0;
      o.position(k, v, p);
      c.position(k, pair[v], q0);
      apply(to_units, q0, q);
      for (int a = 0; a < 3; ++a) {
        e[a] = p[a] - q[a];
        e2 += e[a] * e[a];
        mean[a] += p[a];
        sq[a] += p[a] * p[a];
      }
      pc.error.err_sq += e2;
      max_sq = std::max(max_sq, e2);
      if (k == 0) {
        std::copy(e, e + 3, &base_err[size_t(v) * 3]);
        base_sq = std::max(base_sq, e2);
        continue;
      }
      for (int a = 0; a < 3; ++a) {
        double d = e[a] - base_err[size_t(v) * 3 + a], t = double(fo.targets[(size_t(k - 1) * V + v) * 3 + a]);
        d2 += d * d;
        m2 += t * t;
      }
      disp_sq += d2;
      disp_max = std::max(disp_max, d2);
      frame_max = std::max(frame_max, e2);
      motion = std::max(motion, m2);
    }
    if (n)
      for (int a = 0; a < 3; ++a) pc.error.energy_sq += sq[a] - mean[a] * mean[a] / n;
    if (k == 0) continue;
    TargetError& t = pc.targets[k - 1];
    t.index = k - 1;
    if (k - 1 < o.target_names.size()) t.name = o.target_names[k - 1];
    t.rms = n ? std::sqrt(disp_sq / n) : 0.0;
    t.max = std::sqrt(disp_max);
    t.max_frame = std::sqrt(frame_max);
    t.max_displacement = std::sqrt(motion);
  }
  pc.error.max_error = std::sqrt(max_sq);
  pc.base_max_error = std::sqrt(base_sq);
  return pc;
}

// How well candidate |c| follows original |o|: the summed squared key
// distance of a spread of drawn original vertices to their closest match.
double match_score(const Placed& o, const Matcher& m, const std::vector<uint32_t>& keys) {
  constexpr uint32_t kSamples = 64;
  std::vector<uint32_t> drawn;
  std::vector<uint8_t> r = referenced(*o.f);
  for (uint32_t v = 0; v < o.f->vertex_count; ++v)
    if (r[v]) drawn.push_back(v);
  std::vector<float> q(keys.size() * 3);
  double score = 0;
  const size_t n = std::min<size_t>(kSamples, drawn.size());
  for (size_t i = 0; i < n; ++i) {
    key_trajectory(o, keys, drawn[i * drawn.size() / n], q.data());
    double d;
    if (m.nearest(q.data(), &d) == UINT32_MAX) return std::numeric_limits<double>::infinity();
    score += d;
  }
  return score;
}

// Between equally good candidates: a name in common, then the same place.
int affinity(const Placed& o, const Placed& c) {
  int a = 0;
  if (!o.node_name.empty() && o.node_name == c.node_name) a += 8;
  if (!o.mesh_name.empty() && o.mesh_name == c.mesh_name) a += 4;
  if (o.f->mesh == c.f->mesh && o.f->primitive == c.f->primitive) a += 2;
  if (o.ordinal == c.ordinal) a += 1;
  return a;
}

class Comparer {
 public:
  explicit Comparer(const std::vector<Placed>& cand) : cand_(cand), matchers_(cand.size()) {}

  Status compare(const Placed& o, Comparison* out) {
    const std::vector<uint32_t> keys = key_frames(o.f->target_count + 1);
    int c = choose(o, keys);
    std::string w = where(o.f->mesh, o.f->primitive);
    if (c < 0) return Status::Error(w + ": the candidate has no morph primitive with " + std::to_string(o.f->target_count) + " targets");
    const Placed& p = cand_[size_t(c)];
    if (!p.f->vertex_count) return Status::Error(w + ": the candidate's matching primitive has no vertices");
    Mat4 inv, to_units;
    if (!invert_affine(o.frame, &inv)) return Status::Error(w + ": the original's node transform is singular");
    // Equal placements map exactly: a copy must compare at zero, not at the
    // rounding of a matrix inverse.
    to_units = o.frame == p.frame ? identity() : mul(inv, p.frame);
    bool reordered, unmatched = false;
    std::vector<uint32_t> pair = pair_vertices(o, p, matcher(size_t(c), keys), keys, &reordered, &unmatched);
    if (unmatched) return Status::Error(w + ": positions that are not finite numbers");
    PrimitiveComparison pc = measure(o, p, to_units, pair);
    pc.reordered = reordered;
    add(pc, out);
    return Status::Ok();
  }

 private:
  const Matcher& matcher(size_t c, const std::vector<uint32_t>& keys) {
    if (!matchers_[c]) matchers_[c].reset(new Matcher(cand_[c], keys));
    return *matchers_[c];
  }

  // The candidate primitive of the same target count that follows |o| best.
  int choose(const Placed& o, const std::vector<uint32_t>& keys) {
    std::vector<int> same;
    for (size_t i = 0; i < cand_.size(); ++i)
      if (cand_[i].f->target_count == o.f->target_count) same.push_back(int(i));
    if (same.size() <= 1) return same.empty() ? -1 : same[0];
    int best = -1;
    double best_score = 0;
    for (int i : same) {
      double s = match_score(o, matcher(size_t(i), keys), keys);
      bool tie = best >= 0 && std::fabs(s - best_score) <= 1e-9 * std::max(s, best_score);
      bool better = best < 0 || (tie ? affinity(o, cand_[size_t(i)]) > affinity(o, cand_[size_t(best)]) : s < best_score);
      if (!better) continue;
      best_score = tie ? std::min(s, best_score) : s;
      best = i;
    }
    return best;
  }

  static void add(PrimitiveComparison& pc, Comparison* out) {
    out->error.add(pc.error);
    out->vertices += pc.vertices;
    out->frames = std::max(out->frames, pc.frames);
    ++out->primitives;
    out->reordered = out->reordered || pc.reordered;
    out->base_max_error = std::max(out->base_max_error, pc.base_max_error);
    out->per_primitive.push_back(std::move(pc));
  }

  const std::vector<Placed>& cand_;
  std::vector<std::unique_ptr<Matcher>> matchers_;
};

Status compare_placed(const std::vector<Placed>& orig, const std::vector<Placed>& cand, Comparison* out) {
  *out = Comparison();
  if (orig.empty()) return Status::Error("the original has no primitive with POSITION morph targets");
  Comparer cmp(cand);
  for (const Placed& o : orig) {
    Status st = cmp.compare(o, out);
    if (!st.ok) return st;
    out->vertex_frames += uint64_t(o.f->vertex_count) * (o.f->target_count + 1);
  }
  return Status::Ok();
}

Mat4 to_mat4(const double* m) {
  Mat4 out;
  std::copy(m, m + 16, out.begin());
  return out;
}

// Local matrices of every node and their parents, for world transforms.
struct NodeTree {
  std::vector<Mat4> local;
  std::vector<int> parent;

  explicit NodeTree(const Json& root) {
    const Json& nodes = member(root, "nodes");
    local.assign(nodes.size(), identity());
    parent.assign(nodes.size(), -1);
    for (size_t i = 0; i < nodes.size(); ++i) {
      local[i] = local_matrix(nodes[i]);
      for (const Json& c : member(nodes[i], "children"))
        if (c.is_number_integer() && c.get<int64_t>() >= 0 && c.get<size_t>() < nodes.size()) parent[c.get<size_t>()] = int(i);
    }
  }

  Mat4 world(int n) const {
    Mat4 m = identity();
    for (int depth = 0; n >= 0 && size_t(n) < local.size() && depth < 1000; n = parent[size_t(n)], ++depth)
      m = mul(local[size_t(n)], m);
    return m;
  }

  static Mat4 local_matrix(const Json& n) {
    Mat4 m = identity();
    node_local_matrix(n, m.data());
    return m;
  }
};

// A skinned mesh is drawn through its joints; in the rest pose joint 0's
// world matrix times its inverse bind matrix maps POSITION units to the
// world. Tools that requantise positions change the inverse bind matrices
// (the node transform of a skinned mesh is ignored by viewers).
bool skin_frame(const Document& doc, const NodeTree& tree, const Json& node, Mat4* out) {
  int64_t s = node.value("skin", int64_t(-1));
  const Json& skins = member(doc.json, "skins");
  if (s < 0 || size_t(s) >= skins.size()) return false;
  const Json& joints = member(skins[size_t(s)], "joints");
  if (joints.empty() || !joints[0].is_number_integer()) return false;
  Mat4 ibm = identity();
  int64_t acc = skins[size_t(s)].value("inverseBindMatrices", int64_t(-1));
  if (acc >= 0) {
    std::vector<float> m;
    if (!read_floats(doc, int(acc), 16, &m).ok || m.size() < 16) return false;
    for (size_t k = 0; k < 16; ++k) ibm[k] = m[k];
  }
  *out = mul(tree.world(joints[0].get<int>()), ibm);
  return true;
}

std::vector<Placed> place(const std::vector<MorphFrames>& frames) {
  std::vector<Placed> out;
  for (const MorphFrames& f : frames) {
    Placed p;
    p.f = &f;
    p.ordinal = int(out.size());
    p.frame = to_mat4(f.transform);
    out.push_back(std::move(p));
  }
  return out;
}

// As above, with the names that break ties and, for skinned meshes, the
// frame of their skin.
std::vector<Placed> place(const Document& doc, const std::vector<MorphFrames>& frames) {
  NodeTree tree(doc.json);
  const Json& nodes = member(doc.json, "nodes");
  const Json& meshes = member(doc.json, "meshes");
  std::vector<Placed> out = place(frames);
  for (Placed& p : out) {
    const int mesh = p.f->mesh;
    if (mesh >= 0 && size_t(mesh) < meshes.size()) {
      p.mesh_name = meshes[size_t(mesh)].value("name", "");
      for (const Json& n : member(member(meshes[size_t(mesh)], "extras"), "targetNames"))
        p.target_names.push_back(n.is_string() ? n.get<std::string>() : "");
    }
    for (size_t n = 0; n < nodes.size(); ++n)
      if (nodes[n].value("mesh", -1) == mesh) {
        p.node_name = nodes[n].value("name", "");
        skin_frame(doc, tree, nodes[n], &p.frame);
        break;
      }
  }
  return out;
}

}  // namespace

Status compare_frames(const std::vector<MorphFrames>& orig, const std::vector<MorphFrames>& cand, Comparison* out) {
  return compare_placed(place(orig), place(cand), out);
}

Status compare_documents(const Document& original, const Document& candidate, Comparison* out) {
  std::vector<MorphFrames> fo, fc;
  Status st = extract_frames(original, &fo);
  if (!st.ok) return Status::Error("the original: " + st.message);
  st = extract_frames(candidate, &fc);
  if (!st.ok) return Status::Error("the candidate: " + st.message);
  return compare_placed(place(original, fo), place(candidate, fc), out);
}

Status target_max_errors(const Document& original, const Document& candidate, std::vector<TargetMaxErrors>* out) {
  Comparison c;
  Status st = compare_documents(original, candidate, &c);
  if (!st.ok) return st;
  out->clear();
  for (const PrimitiveComparison& p : c.per_primitive) {
    TargetMaxErrors t;
    t.mesh = p.mesh;
    t.primitive = p.primitive;
    t.base = p.base_max_error;
    for (const TargetError& e : p.targets) {
      t.displacement.push_back(e.max);
      t.frame.push_back(e.max_frame);
    }
    out->push_back(std::move(t));
  }
  return Status::Ok();
}

}  // namespace gltf
}  // namespace dmc
