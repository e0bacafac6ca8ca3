#include "encode_file.h"

#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>

#include "accessor.h"
#include "animation_coder.h"
#include "meshopt_input.h"
#include "morph_file.h"

namespace dmc {
namespace gltf {

namespace {

// How many places reference each accessor: data shared with anything else
// cannot be moved, reordered or dropped.
std::map<int64_t, int> accessor_uses(const Json& root) {
  std::map<int64_t, int> uses;
  auto count = [&](const Json& v) {
    if (v.is_number_integer()) ++uses[v.get<int64_t>()];
  };
  for (const Json& mesh : member(root, "meshes"))
    for (const Json& prim : member(mesh, "primitives")) {
      const Json& attrs = member(prim, "attributes");
      if (attrs.is_object())
        for (auto it = attrs.begin(); it != attrs.end(); ++it) count(*it);
      for (const Json& t : member(prim, "targets"))
        if (t.is_object())
          for (auto it = t.begin(); it != t.end(); ++it) count(*it);
      if (prim.contains("indices")) count(prim["indices"]);
    }
  for (const Json& anim : member(root, "animations"))
    for (const Json& s : member(anim, "samplers")) {
      if (s.contains("input")) count(s["input"]);
      if (s.contains("output")) count(s["output"]);
    }
  for (const Json& skin : member(root, "skins"))
    if (skin.contains("inverseBindMatrices")) count(skin["inverseBindMatrices"]);
  for (const Json& node : member(root, "nodes")) {
    const Json& ext = member(node, "extensions");
    if (!ext.is_object() || !ext.contains("EXT_mesh_gpu_instancing")) continue;
    const Json& attrs = member(ext["EXT_mesh_gpu_instancing"], "attributes");
    if (attrs.is_object())
      for (auto it = attrs.begin(); it != attrs.end(); ++it) count(*it);
  }
  return uses;
}

bool exclusive(const Json& prim, std::map<int64_t, int>& uses, bool targets_only) {
  auto one = [&](const Json& v) { return !v.is_number_integer() || uses[v.get<int64_t>()] <= 1; };
  for (const Json& t : member(prim, "targets"))
    if (t.is_object())
      for (auto it = t.begin(); it != t.end(); ++it)
        if (!one(*it)) return false;
  if (targets_only) return true;
  const Json& attrs = member(prim, "attributes");
  if (attrs.is_object())
    for (auto it = attrs.begin(); it != attrs.end(); ++it)
      if (!one(*it)) return false;
  return !prim.contains("indices") || one(prim["indices"]);
}

bool triangle_mode(const Json& prim) {
  int mode = prim.value("mode", 4);
  return mode == 4 || mode == 5 || mode == 6;
}

bool has_draco(const Json& prim) {
  const Json& e = member(prim, "extensions");
  return e.is_object() && e.contains(kDraco);
}

// T x V x 3 values in the order of |source| (decoded vertex -> input vertex).
std::vector<float> reorder(const std::vector<float>& in, uint32_t V, const std::vector<uint32_t>& source) {
  const size_t Vd = source.size(), T = V ? in.size() / (size_t(V) * 3) : 0;
  std::vector<float> out(T * Vd * 3);
  for (size_t t = 0; t < T; ++t)
    for (size_t v = 0; v < Vd; ++v)
      for (int a = 0; a < 3; ++a) out[(t * Vd + v) * 3 + a] = in[(t * V + source[v]) * 3 + a];
  return out;
}

// The Draco step that balances the base against the targets when there is
// no error target to price candidates against (fixed N and k). The base's
// quantisation error is a constant offset in every frame: worth T times its
// per-frame size in trajectory space, where the features have step Q. It
// costs nothing only below the per-frame precision of the features,
// Q sqrt(N / 3F); a third of that was within half a bit of the best Draco
// plus dmc bytes on the four standard datasets at the paper's levels.
double base_step(const EncodeStats& plan, double scale) {
  double n = std::max<uint32_t>(plan.basis_size, 1), f = double(plan.target_count) + 1;
  return scale * plan.quant_step * std::sqrt(n / (3 * f)) / 3;
}

// Whether a frame sequence's Draco precision and way of coding its targets
// are chosen by pricing (encode_sequence, balanced_draco_bits; above
// kPricedFloats they are not).
bool priced(const MorphPrimitive& mp, const EncodeOptions& codec) {
  return codec.mode == RateMode::kErrorTarget && size_t(mp.target_count()) * mp.vertex_count * 3 <= kPricedFloats;
}

int bits_for_step(double range, double step) {
  if (!(range > 0) || !(step > 0)) return 8;
  int bits = int(std::ceil(std::log2(range / step + 1)));
  return std::max(4, std::min(24, bits));
}

// Position bits for a static mesh: its KG-style error, V step^2 / 4 over the
// spread of the positions, within the error target.
int static_bits(const BaseMesh& base, double error_pct) {
  std::vector<float> p = base.positions();
  double mean[3] = {0, 0, 0}, energy = 0;
  const size_t V = base.vertex_count;
  for (size_t v = 0; v < V; ++v)
    for (int a = 0; a < 3; ++a) mean[a] += p[3 * v + a] / double(V);
  for (size_t v = 0; v < V; ++v)
    for (int a = 0; a < 3; ++a) energy += (p[3 * v + a] - mean[a]) * (p[3 * v + a] - mean[a]);
  double step = 2 * (error_pct / 100) * std::sqrt(energy / std::max<size_t>(V, 1));
  return bits_for_step(position_range(base), step);
}

std::vector<uint8_t> float_bytes(const float* data, size_t count) {
  std::vector<uint8_t> b(count * 4);
  std::memcpy(b.data(), data, b.size());
  return b;
}

// Points the primitive at a new Draco buffer and makes its accessors describe
// the decoded data.
void write_draco(Document* doc, Json& prim, const DracoResult& dr) {
  Json& accessors = doc->json["accessors"];
  const BaseMesh& d = dr.decoded;
  for (auto it = prim["attributes"].begin(); it != prim["attributes"].end(); ++it) {
    const VertexAttribute* a = d.find(it.key());
    Json& acc = accessors[it->get<size_t>()];
    if (a) {
      describe_attribute(acc, it.key(), *a, d.vertex_count);  // encode_draco takes at most 4 components
    } else {
      acc.erase("bufferView");
      acc.erase("byteOffset");
      acc.erase("sparse");
      acc["count"] = d.vertex_count;
    }
  }
  Json indices = {{"componentType", d.vertex_count <= 65535 ? 5123 : 5125},
                  {"count", d.triangles.size()},
                  {"type", "SCALAR"}};
  if (prim.contains("indices")) {
    Json& acc = accessors[prim["indices"].get<size_t>()];
    for (const char* k : {"componentType", "count", "type"}) acc[k] = indices[k];
    acc.erase("bufferView");
    acc.erase("byteOffset");
    acc.erase("sparse");
  } else {
    accessors.push_back(indices);
    prim["indices"] = accessors.size() - 1;
  }
  prim["mode"] = 4;
  prim["extensions"][kDraco] = {{"bufferView", add_buffer_view(doc, dr.bytes)}, {"attributes", dr.attribute_ids}};
}

// One-hot frame animations store a T x F weight matrix that is almost all
// zeros; as a sparse accessor it holds the same values in a fraction of the
// bytes.
uint64_t sparsify_weight_tracks(Document* doc) {
  uint64_t saved = 0;
  Json& root = doc->json;
  std::map<int64_t, bool> done;
  for (Json& anim : root.contains("animations") ? root["animations"] : Json::array()) {
    const Json& samplers = member(anim, "samplers");
    for (const Json& ch : member(anim, "channels")) {
      if (member(ch, "target").value("path", "") != "weights") continue;
      int s = ch.value("sampler", -1);
      if (s < 0 || size_t(s) >= samplers.size() || !samplers[size_t(s)].contains("output")) continue;
      int64_t out = samplers[size_t(s)]["output"].get<int64_t>();
      if (done[out]) continue;
      done[out] = true;
      AccessorInfo info;
      if (!accessor_info(*doc, int(out), &info).ok || info.component_type != 5126 || info.components != 1 ||
          !root["accessors"][size_t(out)].contains("bufferView") || root["accessors"][size_t(out)].contains("sparse"))
        continue;
      std::vector<float> w;
      if (!read_floats(*doc, int(out), 1, &w).ok) continue;
      std::vector<uint32_t> idx;
      std::vector<float> val;
      for (size_t i = 0; i < w.size(); ++i)
        if (w[i] != 0.0f || std::signbit(w[i])) {
          idx.push_back(uint32_t(i));
          val.push_back(w[i]);
        }
      bool wide = w.size() > 65535;
      uint64_t sparse_bytes = idx.size() * ((wide ? 4 : 2) + 4) + 120;
      if (idx.empty() || sparse_bytes * 2 > w.size() * 4) continue;
      std::vector<uint8_t> ib;
      if (wide) {
        ib.resize(idx.size() * 4);
        std::memcpy(ib.data(), idx.data(), ib.size());
      } else {
        for (uint32_t i : idx) {
          ib.push_back(uint8_t(i));
          ib.push_back(uint8_t(i >> 8));
        }
      }
      Json& acc = root["accessors"][size_t(out)];
      acc.erase("bufferView");
      acc.erase("byteOffset");
      acc["sparse"] = {{"count", idx.size()},
                       {"indices", {{"bufferView", add_buffer_view(doc, ib)}, {"componentType", wide ? 5125 : 5123}}},
                       {"values", {{"bufferView", add_buffer_view(doc, float_bytes(val.data(), val.size()))}}}};
      saved += w.size() * 4 - (ib.size() + val.size() * 4);
    }
  }
  return saved;
}

// The first three components of a base attribute as floats (zeros if the
// base lacks it).
std::vector<float> base_attribute(const BaseMesh& b, const char* semantic, uint32_t V) {
  std::vector<float> out(size_t(V) * 3, 0.0f);
  const VertexAttribute* a = b.find(semantic);
  if (!a || a->components < 3 || b.vertex_count != V) return out;
  for (size_t v = 0; v < V; ++v)
    for (int c = 0; c < 3; ++c) out[3 * v + c] = float(a->values[v * a->components + c]);
  return out;
}

// ||B - B~||^2 of a primitive's frames (the denominator of Eq. 16).
double frame_energy(const MorphPrimitive& mp) {
  return frame_error(mp.vertex_count, mp.target_count(), mp.base.data(), mp.targets.data(), mp.base.data(),
                     mp.targets.data())
      .energy_sq;
}

bool known_safe_extension(const std::string& e) {
  static const char* known[] = {"KHR_draco_mesh_compression", "DMC_mesh_morph_compression", "KHR_mesh_quantization",
                                "KHR_lights_punctual", "KHR_materials_variants", "EXT_mesh_gpu_instancing",
                                "EXT_texture_webp", "EXT_meshopt_compression", "KHR_animation_pointer",
                                "KHR_xmp_json_ld", "EXT_lights_image_based"};
  for (const char* k : known)
    if (e == k) return true;
  return e.rfind("KHR_materials_", 0) == 0 || e.rfind("KHR_texture_", 0) == 0;
}

// Points each compressed target attribute of |prim| at one shared accessor
// bounding all of them; the per-target accessors become unreferenced.
void share_target_accessors(Json& root, Json& prim, const std::vector<std::string>& semantics) {
  Json& accessors = root["accessors"];
  for (const std::string& sem : semantics) {
    Json shared;
    bool first = true;
    for (Json& t : prim["targets"]) {
      if (!t.contains(sem)) continue;
      const Json& a = accessors[t[sem].get<size_t>()];
      if (first) {
        shared = {{"componentType", 5126}, {"count", a["count"]}, {"type", "VEC3"}};
        if (a.contains("min")) {
          shared["min"] = a["min"];
          shared["max"] = a["max"];
        }
        first = false;
      } else if (shared.contains("min") && a.contains("min")) {
        for (int i = 0; i < 3; ++i) {
          shared["min"][size_t(i)] = std::min(shared["min"][size_t(i)].get<double>(), a["min"][size_t(i)].get<double>());
          shared["max"][size_t(i)] = std::max(shared["max"][size_t(i)].get<double>(), a["max"][size_t(i)].get<double>());
        }
      }
    }
    if (first) continue;
    accessors.push_back(shared);
    size_t index = accessors.size() - 1;
    for (Json& t : prim["targets"])
      if (t.contains(sem)) t[sem] = index;
  }
}

struct TargetSet {
  std::vector<float> values;  // T x V x 3
  bool present = false;
};

// Targets [t0, t1) of a primitive, as a primitive of their own.
MorphPrimitive slice(const MorphPrimitive& mp, uint32_t t0, uint32_t t1) {
  MorphPrimitive s;
  s.vertex_count = mp.vertex_count;
  s.indices = mp.indices;
  s.base = mp.base;
  s.decoded_base = mp.decoded_base;
  s.predictor_positions = mp.predictor_positions;
  s.keep_displacements = mp.keep_displacements;
  const size_t stride = size_t(mp.vertex_count) * 3;
  s.targets.assign(mp.targets.begin() + long(t0 * stride), mp.targets.begin() + long(t1 * stride));
  return s;
}

// Chunk boundaries: as few chunks as the frame limit allows, balanced.
std::vector<uint32_t> chunk_bounds(uint32_t T, uint32_t max_frames) {
  uint32_t per = std::max<uint32_t>(1, max_frames - 1);
  uint32_t chunks = std::max<uint32_t>(1, (T + per - 1) / per);
  std::vector<uint32_t> b;
  for (uint32_t c = 0; c <= chunks; ++c) b.push_back(uint32_t(uint64_t(T) * c / chunks));
  return b;
}

// Encodes one target attribute as streams of consecutive targets
// [bounds[c], bounds[c + 1]); on success |decoded| holds what loaders get
// (all chunks). With a KG target each chunk gets the share of the error
// budget that its targets have of all targets; with max-error bounds each
// chunk gets its targets' own.
Status encode_attribute(const MorphPrimitive& mp, const EncodeOptions& o, const std::vector<uint32_t>& bounds,
                        std::vector<std::vector<uint8_t>>* streams, EncodeStats* stats, std::vector<float>* decoded) {
  const uint32_t T = mp.target_count(), V = mp.vertex_count;
  const std::vector<float>& base = !mp.predictor_positions.empty() ? mp.predictor_positions
                                   : mp.decoded_base.empty() ? mp.base : mp.decoded_base;
  const bool chunked = bounds.size() > 2;
  const double energy = chunked && o.mode == RateMode::kErrorTarget ? frame_energy(mp) : 0.0;
  streams->clear();
  decoded->clear();  // allocated after the first encode, which needs the memory more
  EncodeStats total;
  for (size_t c = 0; c + 1 < bounds.size(); ++c) {
    MorphPrimitive part = chunked ? slice(mp, bounds[c], bounds[c + 1]) : MorphPrimitive();
    const MorphPrimitive& chunk = chunked ? part : mp;
    EncodeOptions co = o;
    if (c > 0) co.reuse_plan = nullptr;
    if (chunked && o.mode == RateMode::kErrorTarget) {
      double share = double(bounds[c + 1] - bounds[c]) / double(T);
      double budget = std::pow(o.error_pct / 100, 2) * energy * share;
      co.error_pct = 100 * std::sqrt(budget / std::max(frame_energy(chunk), 1e-300));
    }
    if (chunked && o.mode == RateMode::kMaxError && o.max_error.size() == T)
      co.max_error.assign(o.max_error.begin() + bounds[c], o.max_error.begin() + bounds[c + 1]);
    std::vector<uint8_t> stream;
    EncodeStats s;
    Status st = encode_morph(chunk, co, &stream, &s);
    if (!st.ok) return st;
    if (decoded->empty()) decoded->assign(size_t(T) * V * 3, 0.0f);
    st = decode_stream(stream.data(), stream.size(), mp.indices, base, V, chunk.target_count(),
                       decoded->data() + size_t(bounds[c]) * V * 3);
    if (!st.ok) return st;
    if (c == 0) {
      total = s;
    } else {
      total.basis_size = std::max(total.basis_size, s.basis_size);
      for (int i = 0; i < DMC_SECTION_COUNT; ++i) total.section_bytes[i] += s.section_bytes[i];
      total.stream_bytes += s.stream_bytes;
      total.seconds_pca += s.seconds_pca;
      total.seconds_search += s.seconds_search;
      total.seconds_final += s.seconds_final;
      total.exact_encodes += s.exact_encodes;
      total.target_max_error.insert(total.target_max_error.end(), s.target_max_error.begin(),
                                    s.target_max_error.end());
    }
    streams->push_back(std::move(stream));
  }
  if (chunked) {
    // The error of the whole attribute, every frame, as loaders will show it.
    const std::vector<float>& dbase = mp.decoded_base.empty() ? mp.base : mp.decoded_base;
    FrameError e = frame_error(V, T, mp.base.data(), mp.targets.data(), dbase.data(), decoded->data());
    total.target_count = T;
    total.kg_error_pct = e.kg_pct();
    total.max_error = e.max_error;
  }
  total.chunks = uint32_t(streams->size());
  *stats = total;
  return Status::Ok();
}

// Every target accessor the encoder has read is rewritten from memory later,
// so a large input's target bytes can go now: they would otherwise sit
// beside the encoder's own arrays for the whole encode.
Status release_target_data(Document* doc, Json& prim, const TargetSet* sets) {
  constexpr size_t kWorthIt = size_t(64) << 20;
  size_t bytes = 0;
  for (int i = 0; i < 3; ++i) bytes += sets[i].values.size() * sizeof(float);
  if (bytes < kWorthIt) return Status::Ok();
  Json& accessors = doc->json["accessors"];
  for (Json& t : prim["targets"])
    for (int i = 0; i < 3; ++i)
      if (sets[i].present && t.contains(kTargetSemantics[i])) {
        Json& acc = accessors[t[kTargetSemantics[i]].get<size_t>()];
        acc.erase("bufferView");
        acc.erase("byteOffset");
        acc.erase("sparse");
      }
  return compact_buffers(doc);
}

// The extension's reference to the streams of one attribute: one index, or
// the chunk indices in order.
Json view_list(Document* doc, const std::vector<std::vector<uint8_t>>& streams) {
  Json list = Json::array();
  for (const auto& s : streams) list.push_back(add_buffer_view(doc, s));
  return list.size() == 1 ? list[0] : list;
}

// Largest displacement of each target (T x V x 3).
std::vector<double> target_extents(const std::vector<float>& d, uint32_t V) {
  const size_t T = V ? d.size() / (size_t(V) * 3) : 0;
  std::vector<double> out(T, 0.0);
  for (size_t t = 0; t < T; ++t) {
    const float* x = d.data() + t * size_t(V) * 3;
    double m = 0;
    for (size_t v = 0; v < V; ++v)
      m = std::max(m, double(x[3 * v]) * x[3 * v] + double(x[3 * v + 1]) * x[3 * v + 1] +
                          double(x[3 * v + 2]) * x[3 * v + 2]);
    out[t] = std::sqrt(m);
  }
  return out;
}

double largest_distance(const float* a, const float* b, size_t V) {
  double m = 0;
  for (size_t i = 0; i < 3 * V; i += 3) {
    double d2 = 0;
    for (int c = 0; c < 3; ++c) d2 += (double(a[i + c]) - b[i + c]) * (double(a[i + c]) - b[i + c]);
    m = std::max(m, d2);
  }
  return std::sqrt(m);
}

// Per target: the largest vertex error of its frame as loaders show it
// (decoded base + decoded target) and of its displacement alone.
void measure_targets(const MorphPrimitive& mp, const std::vector<float>& loader_base, const std::vector<float>& decoded,
                     PrimitiveReport* rep) {
  const uint32_t V = mp.vertex_count, T = mp.target_count();
  rep->target_error.assign(T, 0.0);
  rep->displacement_error.assign(T, 0.0);
  for (uint32_t t = 0; t < T; ++t) {
    const float* d = mp.targets.data() + size_t(t) * V * 3;
    const float* got = decoded.data() + size_t(t) * V * 3;
    double frame = 0, disp = 0;
    for (size_t i = 0; i < size_t(V) * 3; i += 3) {
      double f2 = 0, d2 = 0;
      for (int c = 0; c < 3; ++c) {
        double e = double(got[i + c]) - d[i + c];
        double f = (double(loader_base[i + c]) + got[i + c]) - (double(mp.base[i + c]) + d[i + c]);
        d2 += e * e;
        f2 += f * f;
      }
      frame = std::max(frame, f2);
      disp = std::max(disp, d2);
    }
    rep->target_error[t] = std::sqrt(frame);
    rep->displacement_error[t] = std::sqrt(disp);
  }
}

double diagonal(const std::vector<float>& p) {
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  for (size_t i = 0; i + 2 < p.size(); i += 3)
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], double(p[i + a]));
      hi[a] = std::max(hi[a], double(p[i + a]));
    }
  double d = 0;
  for (int a = 0; a < 3; ++a) d += hi[a] > lo[a] ? (hi[a] - lo[a]) * (hi[a] - lo[a]) : 0.0;
  return std::sqrt(d);
}

// What the encoder guarantees for each target. Blendshapes are coded as
// displacements, so their bound is on the displacement: a share of the
// target's own extent (so that a small target keeps its shape), and no more
// than |geometry_error|, the error the static geometry itself is given (so
// that a large target is as precise as what it moves); with --max-error,
// what the Draco base leaves of D. Frame sequences are coded against the
// decoded base, so the bound is on the frame itself.
std::vector<double> target_bounds(MorphKind kind, const std::vector<double>& extent, const FileOptions& o,
                                  double base_error, double geometry_error, double diag) {
  const double floor = 1e-6 * std::max(diag, 1e-30);
  std::vector<double> b(extent.size(), std::numeric_limits<double>::infinity());
  const bool shapes = kind == MorphKind::kBlendshapes;
  for (size_t t = 0; t < b.size(); ++t) {
    if (shapes && o.target_error_pct > 0) b[t] = o.target_error_pct / 100 * extent[t];
    if (shapes && o.max_error <= 0 && geometry_error > 0) b[t] = std::min(b[t], geometry_error);
    if (o.max_error > 0) b[t] = std::min(b[t], shapes ? o.max_error - base_error : o.max_error);
    b[t] = std::max(b[t], floor);
  }
  return b;
}

// The largest error static geometry gets at the KG target: its position
// step (static_bits) moves a vertex by at most step sqrt(3) / 2.
double static_geometry_error(const BaseMesh& base, const FileOptions& o) {
  double pct = o.codec.mode == RateMode::kErrorTarget ? o.codec.error_pct : 0.05;
  double step = position_range(base) / (std::exp2(static_bits(base, pct)) - 1);
  return step * std::sqrt(3.0) / 2;
}

bool bounded_mode(MorphKind kind, const FileOptions& o) {
  if (o.codec.mode == RateMode::kFixed) return false;
  return o.max_error > 0 || (kind == MorphKind::kBlendshapes && o.target_error_pct > 0);
}

// State shared by the primitives of one document.
struct Job {
  Document* doc;
  const FileOptions& o;
  EncodeReport* report;
  std::map<int64_t, int> uses;
  double total_work = 0, done_work = 0;
  bool any_dmc = false;
  struct Compact {
    int mesh, prim;
    std::vector<std::string> semantics;
  };
  std::vector<Compact> compact_prims;

  std::function<void(double)> progress_in(double share, double lo, double hi) {
    return [this, share, lo, hi](double f) {
      if (o.progress && total_work > 0) o.progress((done_work + share * (lo + (hi - lo) * f)) / total_work);
    };
  }
};

// A primitive whose bufferViews arrived meshopt-compressed keeps them: its
// data would only lose precision by being quantised again.
bool meshopt_compressed(const Document& doc, const Json& prim) {
  const Json& attrs = member(prim, "attributes");
  if (!attrs.is_object() || !attrs.contains("POSITION") || !attrs["POSITION"].is_number_integer()) return false;
  int64_t a = attrs["POSITION"].get<int64_t>();
  const Json& accessors = member(doc.json, "accessors");
  if (a < 0 || size_t(a) >= accessors.size()) return false;
  int64_t v = accessors[size_t(a)].value("bufferView", int64_t(-1));
  const Json& views = member(doc.json, "bufferViews");
  return v >= 0 && size_t(v) < views.size() && is_meshopt_view(views[size_t(v)]);
}

// Which primitives to compress: those with POSITION targets whose target
// data is theirs alone, and the others' geometry (Draco) unless it arrived
// compressed.
Status select_primitives(Job& job, std::vector<std::pair<int, int>>* todo) {
  return for_each_primitive(job.doc->json, [&](int m, int p, const Json& prim) {
    bool morph = has_position_targets(prim);
    if (morph && !exclusive(prim, job.uses, true)) {
      job.report->notes.push_back(where(m, p) + ": left as is, its target accessors are shared");
      return Status::Ok();
    }
    if (!morph && (!job.o.draco_all || has_draco(prim))) return Status::Ok();
    if (!morph && meshopt_compressed(*job.doc, prim)) {
      job.report->notes.push_back(where(m, p) + ": kept as is, it arrived meshopt-compressed");
      return Status::Ok();
    }
    todo->emplace_back(m, p);
    return Status::Ok();
  });
}

// Draco position bits for a primitive coded in bounded mode: the static
// rule of its KG target, and with --max-error a base error within D / 4
// (a quantisation step s moves a vertex by at most s sqrt(3) / 2).
int bounded_draco_bits(const BaseMesh& base, const FileOptions& o) {
  int bits = static_bits(base, o.codec.mode == RateMode::kErrorTarget ? o.codec.error_pct : 0.05);
  if (o.max_error > 0) bits = std::max(bits, bits_for_step(position_range(base), o.max_error / (2 * std::sqrt(3.0))));
  return bits;
}

// The squared error of one frame's base under Draco's |bits| of position
// quantisation: V vertices, each axis uniform within a step of the range.
double base_error_sq(const BaseMesh& base, uint32_t V, int bits) {
  const double step = position_range(base) / (std::exp2(bits) - 1);
  return double(V) * step * step / 4;
}

// Position bits worth trying: from the coarsest whose error leaves the
// stream half the budget, seven in all (Draco costs about 3 bits per vertex
// per bit, so the best lies within a few bits of that floor).
std::vector<int> candidate_bits(const MorphPrimitive& mp, const BaseMesh& base, double error_pct) {
  const double F = double(mp.target_count()) + 1;
  const double budget = std::pow(error_pct / 100, 2) * frame_energy(mp);
  int lo = 4;
  while (lo < 24 && F * base_error_sq(base, mp.vertex_count, lo) > budget / 2) ++lo;
  std::vector<int> bits;
  for (int b = lo; b <= std::min(24, lo + 6); ++b) bits.push_back(b);
  return bits;
}

// Of |tried|, the bits with the least Draco bytes plus estimated stream bits.
Status cheapest_bits(const BaseMesh& base, const DracoSettings& ds, const std::vector<int>& tried,
                     const std::vector<double>& stream_bits, double chunks, int* bits) {
  double best = std::numeric_limits<double>::infinity();
  *bits = tried.back();
  for (size_t i = 0; i < tried.size(); ++i) {
    if (!std::isfinite(stream_bits[i])) continue;
    DracoSettings trial = ds;
    trial.position_bits = tried[i];
    size_t bytes = 0;
    Status st = draco_size(base, trial, &bytes);
    if (!st.ok) return st;
    double total = 8.0 * double(bytes) + chunks * stream_bits[i];
    if (total < best) {
      best = total;
      *bits = tried[i];
    }
  }
  return Status::Ok();
}

// The Draco precision of a frame sequence, from a plan-only encode on the
// raw base (whose plan the final encode reuses): with a KG target, Draco's
// bytes at each candidate plus the stream the target then leaves (the
// base's offset stays in every frame, MorphPrimitive::keep_displacements),
// the least total winning; otherwise the balanced step of base_step.
Status balanced_draco_bits(Job& job, const MorphPrimitive& mp, const BaseMesh& base, const DracoSettings& ds,
                           double share, PrimitiveReport* rep, std::shared_ptr<const EncodePlan>* plan, int* bits) {
  const FileOptions& o = job.o;
  EncodeOptions plan_options = o.codec;
  plan_options.plan_only = true;
  plan_options.progress = job.progress_in(share, 0.0, 0.5);
  const uint32_t T = mp.target_count();
  std::vector<uint32_t> bounds = chunk_bounds(T, o.max_chunk_frames);
  MorphPrimitive first = bounds.size() > 2 ? slice(mp, 0, bounds[1]) : MorphPrimitive();
  if (bounds.size() > 2 && plan_options.mode == RateMode::kErrorTarget)
    plan_options.error_pct = o.codec.error_pct * std::sqrt(double(bounds[1]) / double(T) * frame_energy(mp) /
                                                           std::max(frame_energy(first), 1e-300));
  const bool search = priced(mp, o.codec);
  std::vector<int> tried = search ? candidate_bits(mp, base, o.codec.error_pct) : std::vector<int>();
  for (int b : tried) plan_options.plan_base_errors.push_back(base_error_sq(base, mp.vertex_count, b));
  std::vector<uint8_t> none;
  EncodeStats ps;
  Status st = encode_morph(bounds.size() > 2 ? first : mp, plan_options, &none, &ps);
  rep->seconds_plan_pca = ps.seconds_pca;
  rep->seconds_plan_search = ps.seconds_search;
  if (!st.ok) return st;
  *plan = ps.plan;
  if (!search) {
    *bits = bits_for_step(position_range(base), base_step(ps, o.draco_step_scale));
    // With few frames the base's own error (about V step^2 / 4) can take
    // the whole budget: keep it within a third of it.
    if (o.codec.mode == RateMode::kErrorTarget) {
      const double budget = std::pow(o.codec.error_pct / 100, 2) * frame_energy(mp);
      while (*bits < 24 && base_error_sq(base, mp.vertex_count, *bits) > budget / 3) ++*bits;
    }
    return Status::Ok();
  }
  return cheapest_bits(base, ds, tried, ps.plan_bits, double(bounds.size() - 1), bits);
}

// POSITION targets under per-target bounds: one stream (PCA across the
// targets, chunked when long) or one stream per target; in kAuto, for
// blendshapes, both, keeping the smaller.
Status encode_bounded(const MorphPrimitive& mp, const EncodeOptions& codec, const FileOptions& o, MorphKind kind,
                      std::vector<std::vector<uint8_t>>* streams, EncodeStats* stats, std::vector<float>* decoded,
                      std::string* representation) {
  const uint32_t T = mp.target_count();
  std::vector<uint32_t> each(T + 1);
  for (uint32_t t = 0; t <= T; ++t) each[t] = t;
  const bool try_pca = o.representation != Representation::kPerTarget;
  const bool try_each = o.representation == Representation::kPerTarget ||
                        (o.representation == Representation::kAuto && kind == MorphKind::kBlendshapes && T > 1 &&
                         T <= 256);
  if (try_pca) {
    Status st = encode_attribute(mp, codec, chunk_bounds(T, o.max_chunk_frames), streams, stats, decoded);
    if (!st.ok) return st;
    *representation = "pca";
  }
  if (!try_each) return Status::Ok();
  // Streams of one target repeat the traversal's gate flags each: the fixed
  // traversal (S0, no flags) is tried beside the chosen strategy.
  bool have = try_pca;
  std::vector<uint8_t> strategies = {codec.strategy};
  if (codec.strategy != 0) strategies.push_back(0);
  for (uint8_t strategy : strategies) {
    EncodeOptions co = codec;
    co.strategy = strategy;
    std::vector<std::vector<uint8_t>> s2;
    EncodeStats st2;
    std::vector<float> d2;
    Status st = encode_attribute(mp, co, each, &s2, &st2, &d2);
    if (!st.ok) return st;
    if (!have || st2.stream_bytes < stats->stream_bytes) {
      *streams = std::move(s2);
      *stats = st2;
      *decoded = std::move(d2);
      *representation = "per-target";
      have = true;
    }
  }
  return Status::Ok();
}

// A frame sequence's POSITION streams. Behind a quantised base, the targets
// coded as given leave the base's offset as error in every frame; coded
// relative to the decoded base, the features absorb part of that offset at
// no cost where their step is fine. Which wins depends on the rate, so with
// an error target both are encoded and the smaller kept (large inputs:
// against the decoded base only, see kPricedFloats).
Status encode_sequence(MorphPrimitive& mp, const EncodeOptions& codec, const FileOptions& o,
                       std::vector<std::vector<uint8_t>>* streams, EncodeStats* stats, std::vector<float>* decoded) {
  const std::vector<uint32_t> bounds = chunk_bounds(mp.target_count(), o.max_chunk_frames);
  const bool both = !mp.decoded_base.empty() && priced(mp, codec);
  mp.keep_displacements = both;
  Status st = encode_attribute(mp, codec, bounds, streams, stats, decoded);
  if (!st.ok || !both) return st;
  mp.keep_displacements = false;
  std::vector<std::vector<uint8_t>> s2;
  EncodeStats st2;
  std::vector<float> d2;
  st = encode_attribute(mp, codec, bounds, &s2, &st2, &d2);
  if (!st.ok) return st;
  if (st2.stream_bytes < stats->stream_bytes) {
    *streams = std::move(s2);
    *stats = st2;
    *decoded = std::move(d2);
  } else {
    mp.keep_displacements = true;
  }
  return Status::Ok();
}

// The extension's POSITION streams: the first, and the rest as chunks.
void set_position_views(Document* doc, Json& ext, const std::vector<std::vector<uint8_t>>& streams) {
  Json views = view_list(doc, streams);
  if (views.is_array()) {
    ext["bufferView"] = views[0];
    views.erase(0);
    ext["chunks"] = views;
  } else {
    ext["bufferView"] = views;
  }
}

// Rewrites |prim|'s target accessors of |sem| to describe |data| (float32,
// T x V x 3), with the data itself only when |keep_data|.
void place_targets(Document* doc, Json& prim, const char* sem, const std::vector<float>& data, uint32_t V,
                   bool keep_data) {
  Json& targets = prim["targets"];
  Json& accessors = doc->json["accessors"];
  for (size_t k = 0; k < targets.size(); ++k) {
    if (!targets[k].contains(sem)) continue;
    Json& acc = accessors[targets[k][sem].get<size_t>()];
    const float* t = data.data() + k * size_t(V) * 3;
    acc.erase("bufferView");
    acc.erase("byteOffset");
    acc.erase("sparse");
    acc.erase("normalized");
    acc["componentType"] = 5126;
    acc["count"] = V;
    if (std::string(sem) == "POSITION" || acc.contains("min")) set_bounds(acc, t, V);
    if (keep_data) set_target_data(doc, acc, t, V);
  }
}

// NORMAL and TANGENT targets: compressed as streams of their own, kept, or
// left to loaders to recompute.
Status encode_extra_targets(Job& job, Json& prim, Json& ext, int m, int p, const MorphPrimitive& mp,
                            const std::vector<float>& loader_positions, const BaseMesh& loader_base,
                            TargetSet* sets, PrimitiveReport* rep) {
  const FileOptions& o = job.o;
  const uint32_t Vd = mp.vertex_count;
  EncodeReport* report = job.report;
  for (int i = 1; i < 3; ++i) {
    if (!sets[i].present) continue;
    const char* sem = kTargetSemantics[i];
    if (o.target_normals == TargetNormals::kKeep) {
      place_targets(job.doc, prim, sem, sets[i].values, Vd, true);
      report->notes.push_back(where(m, p) + ": target " + sem + " kept uncompressed");
    } else if (o.target_normals == TargetNormals::kRecompute) {
      for (Json& t : prim["targets"]) t.erase(sem);
      ext["recomputeNormals"] = true;
      report->notes.push_back(where(m, p) + ": target " + sem + " dropped; loaders recompute it from the positions");
    } else {
      MorphPrimitive nm;
      nm.vertex_count = Vd;
      nm.indices = mp.indices;
      nm.targets = sets[i].values;
      nm.predictor_positions = loader_positions;
      // Frame 0 of this attribute is the base's own normals (or tangents),
      // as decoded: the error is measured on normals, not positions.
      nm.base = base_attribute(loader_base, sem, Vd);
      EncodeOptions no = o.codec;
      no.mode = o.codec.mode == RateMode::kFixed ? RateMode::kFixed : RateMode::kErrorTarget;
      no.error_pct = o.normal_error_pct;
      std::vector<std::vector<uint8_t>> ns;
      std::vector<float> nd;
      EncodeStats nstats;
      Status st = encode_attribute(nm, no, chunk_bounds(nm.target_count(), o.max_chunk_frames), &ns, &nstats, &nd);
      if (!st.ok) return Status::Error(where(m, p) + ": target " + sem + ": " + st.message);
      ext["attributes"][sem] = view_list(job.doc, ns);
      place_targets(job.doc, prim, sem, nd, Vd, o.fallback);
      rep->extra.emplace_back(sem, nstats);
      report->notes.push_back(where(m, p) + ": target " + sem + " compressed (" + std::to_string(nstats.stream_bytes) +
                              " bytes)");
    }
  }
  return Status::Ok();
}

// Gives |prim| accessors of its own where it shares attribute or index
// accessors with another primitive (two eyes with one WEIGHTS_0): Draco
// rewrites the accessors of what it compresses, so each primitive needs its
// own; the data stays shared until nothing references it.
void own_accessors(Document* doc, Json& prim, std::map<int64_t, int>& uses) {
  Json& accessors = doc->json["accessors"];
  auto own = [&](Json& ref) {
    if (!ref.is_number_integer()) return;
    int64_t a = ref.get<int64_t>();
    if (uses[a] <= 1 || a < 0 || size_t(a) >= accessors.size()) return;
    --uses[a];
    accessors.push_back(accessors[size_t(a)]);
    ref = accessors.size() - 1;
    uses[int64_t(accessors.size() - 1)] = 1;
  };
  if (prim.contains("attributes") && prim["attributes"].is_object())
    for (auto it = prim["attributes"].begin(); it != prim["attributes"].end(); ++it) own(*it);
  if (prim.contains("indices")) own(prim["indices"]);
}

Status encode_primitive(Job& job, int m, int p) {
  Document* doc = job.doc;
  const FileOptions& o = job.o;
  EncodeReport* report = job.report;
  Json& prim = doc->json["meshes"][size_t(m)]["primitives"][size_t(p)];
  if (o.base == BaseMode::kDraco && !has_draco(prim) && triangle_mode(prim)) own_accessors(doc, prim, job.uses);
  const bool morph = has_position_targets(prim);
  // A base that arrived meshopt-compressed stays so: quantised again by
  // Draco it would lose precision and, after the transport's compression,
  // gain no bytes; only its targets are coded.
  const bool draco = o.base == BaseMode::kDraco && !has_draco(prim) && !meshopt_compressed(*doc, prim) &&
                     triangle_mode(prim) && exclusive(prim, job.uses, false);
  if (!morph && !draco) return Status::Ok();
  if (o.base == BaseMode::kDraco && !has_draco(prim) && !draco && morph)
    report->notes.push_back(where(m, p) + ": base kept as is (" +
                            (triangle_mode(prim) ? "its accessors are shared" : "not a triangle mode") + ")");
  BaseMesh base;
  Status st = read_base_mesh(*doc, prim, &base);
  if (!st.ok) return Status::Error(where(m, p) + ": " + st.message);
  const uint32_t V = base.vertex_count;
  TargetSet sets[3];
  if (morph) {
    for (int i = 0; i < 3; ++i) {
      st = read_target_attribute(*doc, prim, kTargetSemantics[i], V, &sets[i].values, &sets[i].present);
      if (!st.ok) return Status::Error(where(m, p) + ": " + st.message);
    }
    st = release_target_data(doc, prim, sets);
    if (!st.ok) return Status::Error(where(m, p) + ": " + st.message);
  }

  PrimitiveReport rep;
  const auto started = std::chrono::steady_clock::now();
  auto since = [](std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
  };
  rep.mesh = m;
  rep.primitive = p;
  rep.kind = morph_kind(*doc, m);
  for (const Json& n : member(member(doc->json["meshes"][size_t(m)], "extras"), "targetNames"))
    rep.target_names.push_back(n.is_string() ? n.get<std::string>() : std::string());
  const bool bounded = morph && bounded_mode(rep.kind, o);
  const double share = double(V) * double(member(prim, "targets").size() + 1);
  MorphPrimitive mp;
  mp.vertex_count = V;
  mp.indices = base.triangles;
  mp.base = base.positions();
  mp.targets = std::move(sets[0].values);  // the largest array: one copy only
  if (morph && V == 0) return Status::Error(where(m, p) + ": primitive has no vertices");

  BaseMesh decoded_base_mesh;
  std::shared_ptr<const EncodePlan> plan;
  if (draco) {
    DracoSettings ds = o.draco;
    if (ds.position_bits <= 0) {
      if (morph && !bounded) st = balanced_draco_bits(job, mp, base, ds, share, &rep, &plan, &ds.position_bits);
      else if (morph) ds.position_bits = bounded_draco_bits(base, o);
      else ds.position_bits = static_bits(base, o.codec.mode == RateMode::kErrorTarget ? o.codec.error_pct : 0.05);
      if (!st.ok) return Status::Error(where(m, p) + ": " + st.message);
    }
    DracoResult dr;
    const auto draco_started = std::chrono::steady_clock::now();
    st = encode_draco(base, ds, &dr);
    rep.seconds_draco = since(draco_started);
    if (!st.ok) return Status::Error(where(m, p) + ": " + st.message);
    rep.draco_bytes = dr.bytes.size();
    rep.draco_position_bits = ds.position_bits;
    if (morph) {
      mp.vertex_count = dr.decoded.vertex_count;
      mp.indices = dr.decoded.triangles;
      mp.base = reorder(mp.base, V, dr.source);
      mp.targets = reorder(mp.targets, V, dr.source);
      mp.decoded_base = dr.decoded.positions();
      for (int i = 1; i < 3; ++i)
        if (sets[i].present) sets[i].values = reorder(sets[i].values, V, dr.source);
    }
    write_draco(doc, prim, dr);
    decoded_base_mesh = std::move(dr.decoded);
  }
  if (!morph) {
    rep.seconds_total = since(started);
    report->primitives.push_back(rep);
    return Status::Ok();
  }

  const uint32_t Vd = mp.vertex_count;
  // What loaders see as the base, and what the decoder predicts from.
  const std::vector<float> loader_positions = mp.decoded_base.empty() ? mp.base : mp.decoded_base;
  rep.base_max_error = largest_distance(loader_positions.data(), mp.base.data(), Vd);
  rep.target_extent = target_extents(mp.targets, Vd);
  Json ext = Json::object();
  std::vector<std::vector<uint8_t>> streams;
  std::vector<float> decoded;
  EncodeOptions final_options = o.codec;
  final_options.progress = job.progress_in(share, plan ? 0.5 : 0.0, 1.0);
  if (bounded) {
    rep.target_bound = target_bounds(rep.kind, rep.target_extent, o, rep.base_max_error,
                                     static_geometry_error(base, o), diagonal(mp.base));
    final_options.mode = RateMode::kMaxError;
    final_options.max_error = rep.target_bound;
    if (rep.kind == MorphKind::kBlendshapes) {
      // Displacements, not frames: a target is zero where it does not move,
      // whatever the base's quantisation did there.
      mp.predictor_positions = loader_positions;
      mp.decoded_base.clear();
      // ... and zero where no target moves a vertex, exactly.
      final_options.centre = false;
    }
    st = encode_bounded(mp, final_options, o, rep.kind, &streams, &rep.stats, &decoded, &rep.representation);
  } else {
    final_options.reuse_plan = plan;
    rep.representation = "pca";
    st = encode_sequence(mp, final_options, o, &streams, &rep.stats, &decoded);
  }
  if (!st.ok) return Status::Error(where(m, p) + ": " + st.message);
  measure_targets(mp, loader_positions, decoded, &rep);
  set_position_views(doc, ext, streams);
  place_targets(doc, prim, "POSITION", decoded, Vd, o.fallback);

  st = encode_extra_targets(job, prim, ext, m, p, mp, loader_positions, draco ? decoded_base_mesh : base, sets, &rep);
  if (!st.ok) return st;
  prim["extensions"][kExtension] = ext;
  job.done_work += share;
  if (o.compact_accessors && !o.fallback) {
    std::vector<std::string> sems = {"POSITION"};
    if (ext.contains("attributes"))
      for (auto it = ext["attributes"].begin(); it != ext["attributes"].end(); ++it) sems.push_back(it.key());
    job.compact_prims.push_back({m, p, sems});
  }
  rep.seconds_total = since(started);
  report->primitives.push_back(rep);
  job.any_dmc = true;
  return Status::Ok();
}

// Shared target accessors, when no extension the file uses could refer to
// the accessors being renumbered; sparse weight tracks; extension lists.
void finish_document(Job& job) {
  Document* doc = job.doc;
  bool safe = true;
  for (const Json& e : member(doc->json, "extensionsUsed"))
    if (!e.is_string() || !known_safe_extension(e.get<std::string>())) safe = false;
  if (!job.compact_prims.empty() && !safe)
    job.report->notes.push_back("per-target accessors kept: the file uses extensions dmc does not know");
  if (safe) {
    for (const auto& c : job.compact_prims)
      share_target_accessors(doc->json, doc->json["meshes"][size_t(c.mesh)]["primitives"][size_t(c.prim)], c.semantics);
    // Accessors nothing references (the input's own, or those compression
    // replaced) go, and with them their data.
    drop_unreferenced_accessors(doc->json);
  }
  // One-hot frame tracks first: as sparse floats they are smaller still.
  if (job.o.sparse_animations) job.report->animation_bytes_saved = sparsify_weight_tracks(doc);
  if (job.o.compact_animations) {
    AnimationReport a;
    compact_animations(doc, &a);
    if (a.constant_tracks + a.integer_tracks + a.rounded_tracks > 0)
      job.report->notes.push_back("animations: " + std::to_string(a.constant_tracks) + " constant tracks to one key, " +
                                  std::to_string(a.integer_tracks) + " tracks as 16-bit integers, " +
                                  std::to_string(a.rounded_tracks) + " to 16 significant bits (" +
                                  std::to_string(a.bytes_before) + " -> " + std::to_string(a.bytes_after) +
                                  " bytes)");
  }
  if (job.any_dmc) declare_extension(&doc->json, kExtension, !job.o.fallback);
  bool any_draco = false;
  for_each_primitive(doc->json, [&](int, int, const Json& prim) {
    any_draco = any_draco || has_draco(prim);
    return Status::Ok();
  });
  if (any_draco) declare_extension(&doc->json, kDraco, true);
}

}  // namespace

Status encode_document(Document* doc, const FileOptions& o, EncodeReport* report) {
  const Json& used = member(doc->json, "extensionsUsed");
  for (const Json& e : used)
    if (e == kExtension) {
      // Draco bases stay: the encoder reads them as any Draco input, and
      // primitives it does not recompress keep their Draco buffers.
      Status st = decode_document(doc, false);
      if (!st.ok) return st;
      break;
    }
  for (const Json& e : member(doc->json, "extensionsRequired"))
    if (e.is_string() && e != kDraco && e != kExtension && e != "KHR_mesh_quantization" && e != kMeshopt)
      report->notes.push_back("file requires " + e.get<std::string>() + ", which dmc passes through untouched");
  if (!(o.max_error >= 0) || !std::isfinite(o.max_error)) return Status::Error("max error must be a positive number");
  if (!(o.target_error_pct >= 0) || !std::isfinite(o.target_error_pct))
    return Status::Error("target error must be a positive percentage");

  Job job{doc, o, report, accessor_uses(doc->json), 0, 0, false, {}};
  std::vector<std::pair<int, int>> todo;
  Status st = select_primitives(job, &todo);
  if (!st.ok) return st;
  // Progress: each primitive's share is its vertex-frames; within it the
  // plan (Draco path) and the final encode take halves.
  for (auto [m, p] : todo) {
    const Json& prim = doc->json["meshes"][size_t(m)]["primitives"][size_t(p)];
    AccessorInfo info;
    if (accessor_info(*doc, member(prim, "attributes").value("POSITION", -1), &info).ok)
      job.total_work += double(info.count) * double(member(prim, "targets").size() + 1);
  }
  for (auto [m, p] : todo) {
    st = encode_primitive(job, m, p);
    if (!st.ok) return st;
  }
  finish_document(job);
  return Status::Ok();
}

}  // namespace gltf
}  // namespace dmc
