#include "morph_kind.h"

#include <cmath>

#include "accessor.h"

namespace dmc {
namespace gltf {

namespace {

enum class Track { kConstant, kFrames, kMixed };

// A key shows one frame, or a cross-fade between two consecutive frames:
// non-zero weights on at most two adjacent targets, summing to 1 (or none:
// the base frame).
bool frame_key(const float* w, size_t T) {
  size_t first = T, count = 0;
  double sum = 0;
  for (size_t t = 0; t < T; ++t)
    if (std::fabs(w[t]) > 1e-6f) {
      if (count == 0) first = t;
      else if (t != first + 1 && !(first == 0 && t == T - 1)) return false;
      if (++count > 2) return false;
      sum += w[t];
    }
  return count == 0 || std::fabs(sum - 1.0) < 1e-3;
}

// How one weights track drives the targets: |w| holds keys x T values.
Track classify_track(const std::vector<float>& w, size_t T) {
  if (T == 0 || w.size() < T) return Track::kConstant;
  const size_t keys = w.size() / T;
  bool changes = false;
  for (size_t k = 0; k < keys; ++k) {
    if (!frame_key(&w[k * T], T)) return Track::kMixed;
    for (size_t t = 0; t < T && !changes; ++t) changes = w[k * T + t] != w[t];
  }
  return changes ? Track::kFrames : Track::kConstant;
}

}  // namespace

MorphKind morph_kind(const Document& doc, int mesh) {
  const Json& root = doc.json;
  const Json& nodes = member(root, "nodes");
  const Json& meshes = member(root, "meshes");
  size_t T = 0;
  if (mesh >= 0 && size_t(mesh) < meshes.size())
    for (const Json& p : member(meshes[size_t(mesh)], "primitives")) T = std::max(T, member(p, "targets").size());
  bool stepped = false;
  for (const Json& anim : member(root, "animations")) {
    const Json& samplers = member(anim, "samplers");
    for (const Json& ch : member(anim, "channels")) {
      const Json& target = member(ch, "target");
      if (!target.is_object() || target.value("path", "") != "weights") continue;
      int node = target.value("node", -1), s = ch.value("sampler", -1);
      if (node < 0 || size_t(node) >= nodes.size() || member(nodes[size_t(node)], "mesh") != Json(mesh)) continue;
      if (s < 0 || size_t(s) >= samplers.size()) continue;
      std::vector<float> w;
      if (!read_floats(doc, samplers[size_t(s)].value("output", -1), 1, &w).ok) continue;
      Track k = classify_track(w, T);
      if (k == Track::kMixed) return MorphKind::kBlendshapes;
      if (k == Track::kFrames) stepped = true;
    }
  }
  return stepped ? MorphKind::kFrameSequence : MorphKind::kBlendshapes;
}

const char* morph_kind_name(MorphKind k) { return k == MorphKind::kFrameSequence ? "frame sequence" : "blendshapes"; }

}  // namespace gltf
}  // namespace dmc
