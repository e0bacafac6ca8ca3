#include "morph_file.h"

#include <charconv>
#include <cmath>
#include <limits>
#include <map>

#include "accessor.h"

namespace dmc {
namespace gltf {

namespace {

std::string where(int m, int p) {
  return "mesh " + std::to_string(m) + " primitive " + std::to_string(p);
}

// How many places reference each accessor; a target accessor shared with
// anything else cannot lose its data.
std::map<int64_t, int> accessor_uses(const Json& root) {
  std::map<int64_t, int> uses;
  auto count = [&](const Json& v) {
    if (v.is_number_integer()) ++uses[v.get<int64_t>()];
  };
  for (const Json& mesh : member(root, "meshes"))
    for (const Json& prim : member(mesh, "primitives")) {
      const Json attrs = prim.value("attributes", Json::object());
      for (const auto& kv : attrs.items()) count(kv.value());
      for (const Json& t : member(prim, "targets"))
        for (const auto& kv : t.items()) count(kv.value());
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
    const Json inst = node.value("extensions", Json::object()).value("EXT_mesh_gpu_instancing", Json::object());
    const Json attrs = inst.value("attributes", Json::object());
    for (const auto& kv : attrs.items()) count(kv.value());
  }
  return uses;
}

int position_accessor(const Json& prim) {
  const Json& attrs = prim.value("attributes", Json::object());
  return attrs.contains("POSITION") && attrs["POSITION"].is_number_integer() ? attrs["POSITION"].get<int>()
                                                                            : -1;
}

bool has_position_targets(const Json& prim) {
  for (const Json& t : member(prim, "targets"))
    if (t.is_object() && t.contains("POSITION")) return true;
  return false;
}

// Reads the base, the triangles and the POSITION targets of a primitive.
Status read_morph(const Document& doc, const Json& prim, MorphPrimitive* out) {
  int pos = position_accessor(prim);
  if (pos < 0) return Status::Error("no POSITION attribute");
  if (prim.value("extensions", Json::object()).contains("KHR_draco_mesh_compression"))
    return Status::Error("Draco-compressed base meshes are not supported yet");
  AccessorInfo info;
  Status st = accessor_info(doc, pos, &info);
  if (!st.ok) return st;
  if (!info.has_data) return Status::Error("POSITION accessor has no data");
  out->vertex_count = uint32_t(info.count);
  st = read_floats(doc, pos, 3, &out->base);
  if (!st.ok) return Status::Error("POSITION: " + st.message);
  st = primitive_triangles(doc, prim, out->vertex_count, &out->indices);
  if (!st.ok) return st;
  const Json& targets = prim["targets"];
  out->targets.assign(targets.size() * out->base.size(), 0.0f);
  for (size_t k = 0; k < targets.size(); ++k) {
    if (!targets[k].contains("POSITION")) continue;
    int acc = targets[k]["POSITION"].get<int>();
    AccessorInfo ti;
    st = accessor_info(doc, acc, &ti);
    if (!st.ok) return st;
    if (ti.count != info.count)
      return Status::Error("target " + std::to_string(k) + " has " + std::to_string(ti.count) +
                           " vertices, the base has " + std::to_string(info.count));
    std::vector<float> t;
    st = read_floats(doc, acc, 3, &t);
    if (!st.ok) return Status::Error("target " + std::to_string(k) + ": " + st.message);
    std::copy(t.begin(), t.end(), out->targets.begin() + long(k * out->base.size()));
  }
  for (float f : out->base)
    if (!std::isfinite(f)) return Status::Error("POSITION contains NaN or infinity");
  for (float f : out->targets)
    if (!std::isfinite(f)) return Status::Error("a target contains NaN or infinity");
  return Status::Ok();
}

// The shortest decimal that reads back as the same float32, as a JSON number.
Json short_float(float f) {
  char buf[32];
  auto res = std::to_chars(buf, buf + sizeof(buf), f);
  return Json::parse(std::string(buf, res.ptr), nullptr, false);
}

void set_bounds(Json& accessor, const float* data, uint32_t V) {
  float lo[3], hi[3];
  for (int a = 0; a < 3; ++a) {
    lo[a] = std::numeric_limits<float>::infinity();
    hi[a] = -std::numeric_limits<float>::infinity();
  }
  for (uint32_t v = 0; v < V; ++v)
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], data[3 * v + a]);
      hi[a] = std::max(hi[a], data[3 * v + a]);
    }
  if (V == 0)
    for (int a = 0; a < 3; ++a) lo[a] = hi[a] = 0;
  accessor["min"] = {short_float(lo[0]), short_float(lo[1]), short_float(lo[2])};
  accessor["max"] = {short_float(hi[0]), short_float(hi[1]), short_float(hi[2])};
}

Status decode_stream(const uint8_t* data, size_t size, const std::vector<uint32_t>& tris,
                     const std::vector<float>& base, uint32_t V, uint32_t T, std::vector<float>* out) {
  dmc_info info;
  const char* detail = nullptr;
  dmc_result r = dmc_read_info(data, size, nullptr, &info, &detail);
  if (r != DMC_OK)
    return Status::Error(std::string("dmc stream: ") + dmc_result_string(r) + ": " + (detail ? detail : ""));
  if (info.vertex_count != V || info.target_count != T)
    return Status::Error("dmc stream is for " + std::to_string(info.vertex_count) + " vertices and " +
                         std::to_string(info.target_count) + " targets, the primitive has " +
                         std::to_string(V) + " and " + std::to_string(T));
  out->assign(info.output_floats, 0.0f);
  dmc_decode_params p = {};
  p.indices = tris.data();
  p.index_count = tris.size();
  p.base_positions = base.data();
  p.targets = out->data();
  p.target_floats = out->size();
  r = dmc_decode(data, size, &p);
  if (r != DMC_OK)
    return Status::Error(std::string("dmc stream: ") + dmc_result_string(r) + ": " +
                         (p.error_detail ? p.error_detail : ""));
  return Status::Ok();
}

// Base, triangles and stream of a primitive carrying our extension.
Status read_compressed(const Document& doc, const Json& prim, MorphPrimitive* mp, const uint8_t** data,
                       size_t* size) {
  const Json& ext = prim["extensions"][kExtension];
  if (!ext.is_object() || !ext.contains("bufferView") || !ext["bufferView"].is_number_integer())
    return Status::Error(std::string(kExtension) + " has no bufferView");
  Status st = buffer_view_bytes(doc, ext["bufferView"].get<int>(), data, size);
  if (!st.ok) return st;
  int pos = position_accessor(prim);
  if (pos < 0) return Status::Error("no POSITION attribute");
  AccessorInfo info;
  st = accessor_info(doc, pos, &info);
  if (!st.ok) return st;
  mp->vertex_count = uint32_t(info.count);
  st = read_floats(doc, pos, 3, &mp->base);
  if (!st.ok) return st;
  return primitive_triangles(doc, prim, mp->vertex_count, &mp->indices);
}

template <typename F>
Status for_each_primitive(const Json& root, F&& f) {
  const Json& meshes = member(root, "meshes");
  for (size_t m = 0; m < meshes.size(); ++m) {
    const Json& prims = member(meshes[m], "primitives");
    for (size_t p = 0; p < prims.size(); ++p) {
      Status st = f(int(m), int(p), prims[p]);
      if (!st.ok) return st;
    }
  }
  return Status::Ok();
}

bool is_compressed(const Json& prim) {
  return prim.value("extensions", Json::object()).contains(kExtension);
}

}  // namespace

Status encode_document(Document* doc, const EncodeOptions& options, EncodeReport* report) {
  if (doc->json.contains("extensionsUsed"))
    for (const Json& e : doc->json["extensionsUsed"])
      if (e == kExtension) {
        Status st = decode_document(doc);
        if (!st.ok) return st;
        break;
      }
  std::map<int64_t, int> uses = accessor_uses(doc->json);
  std::vector<std::pair<int, int>> todo;
  Status st = for_each_primitive(doc->json, [&](int m, int p, const Json& prim) {
    if (!has_position_targets(prim)) return Status::Ok();
    for (const Json& t : prim["targets"])
      if (t.contains("POSITION") && uses[t["POSITION"].get<int64_t>()] > 1) {
        report->notes.push_back(where(m, p) + ": left as is, its target accessors are shared");
        return Status::Ok();
      }
    todo.emplace_back(m, p);
    return Status::Ok();
  });
  if (!st.ok) return st;
  bool any = false;
  for (auto [m, p] : todo) {
    Json& prim = doc->json["meshes"][size_t(m)]["primitives"][size_t(p)];
    MorphPrimitive mp;
    st = read_morph(*doc, prim, &mp);
    if (!st.ok) return Status::Error(where(m, p) + ": " + st.message);
    std::vector<uint8_t> stream;
    PrimitiveReport pr;
    pr.mesh = m;
    pr.primitive = p;
    st = encode_morph(mp, options, &stream, &pr.stats);
    if (!st.ok) return Status::Error(where(m, p) + ": " + st.message);
    std::vector<float> decoded;
    st = decode_stream(stream.data(), stream.size(), mp.indices, mp.base, mp.vertex_count, mp.target_count(), &decoded);
    if (!st.ok) return Status::Error(where(m, p) + ": " + st.message);
    int view = add_buffer_view(doc, stream);
    Json& targets = prim["targets"];
    for (size_t k = 0; k < targets.size(); ++k) {
      if (!targets[k].contains("POSITION")) continue;
      Json& acc = doc->json["accessors"][targets[k]["POSITION"].get<size_t>()];
      acc.erase("bufferView");
      acc.erase("byteOffset");
      acc.erase("sparse");
      acc.erase("normalized");
      acc["componentType"] = 5126;
      set_bounds(acc, decoded.data() + k * size_t(mp.vertex_count) * 3, mp.vertex_count);
    }
    prim["extensions"][kExtension] = {{"bufferView", view}};
    report->primitives.push_back(pr);
    any = true;
  }
  if (any) declare_extension(&doc->json, kExtension, true);
  return Status::Ok();
}

Status find_streams(const Document& doc, std::vector<StreamRef>* out) {
  return for_each_primitive(doc.json, [&](int m, int p, const Json& prim) {
    if (!is_compressed(prim)) return Status::Ok();
    StreamRef ref;
    ref.mesh = m;
    ref.primitive = p;
    const Json& ext = prim["extensions"][kExtension];
    if (!ext.is_object() || !ext.contains("bufferView") || !ext["bufferView"].is_number_integer())
      return Status::Error(where(m, p) + ": " + kExtension + " has no bufferView");
    Status st = buffer_view_bytes(doc, ext["bufferView"].get<int>(), &ref.data, &ref.size);
    if (!st.ok) return Status::Error(where(m, p) + ": " + st.message);
    out->push_back(ref);
    return Status::Ok();
  });
}

Status decode_document(Document* doc) {
  std::vector<std::pair<int, int>> todo;
  Status st = for_each_primitive(doc->json, [&](int m, int p, const Json& prim) {
    if (is_compressed(prim)) todo.emplace_back(m, p);
    return Status::Ok();
  });
  if (!st.ok) return st;
  for (auto [m, p] : todo) {
    Json& prim = doc->json["meshes"][size_t(m)]["primitives"][size_t(p)];
    MorphPrimitive mp;
    const uint8_t* data;
    size_t size;
    st = read_compressed(*doc, prim, &mp, &data, &size);
    if (!st.ok) return Status::Error(where(m, p) + ": " + st.message);
    Json& targets = prim["targets"];
    std::vector<float> decoded;
    st = decode_stream(data, size, mp.indices, mp.base, mp.vertex_count, uint32_t(targets.size()), &decoded);
    if (!st.ok) return Status::Error(where(m, p) + ": " + st.message);
    const size_t stride = size_t(mp.vertex_count) * 3;
    for (size_t k = 0; k < targets.size(); ++k) {
      if (!targets[k].contains("POSITION")) continue;
      std::vector<uint8_t> bytes(stride * 4);
      std::memcpy(bytes.data(), decoded.data() + k * stride, bytes.size());
      int view = add_buffer_view(doc, bytes);
      Json& acc = doc->json["accessors"][targets[k]["POSITION"].get<size_t>()];
      acc["bufferView"] = view;
      acc["componentType"] = 5126;
      set_bounds(acc, decoded.data() + k * stride, mp.vertex_count);
    }
    prim["extensions"].erase(kExtension);
    if (prim["extensions"].empty()) prim.erase("extensions");
  }
  drop_extension_if_unused(&doc->json, kExtension);
  return Status::Ok();
}

Status extract_frames(const Document& doc, std::vector<MorphFrames>* out) {
  return for_each_primitive(doc.json, [&](int m, int p, const Json& prim) {
    if (!has_position_targets(prim)) return Status::Ok();
    MorphFrames f;
    f.mesh = m;
    f.primitive = p;
    MorphPrimitive mp;
    Status st;
    if (is_compressed(prim)) {
      const uint8_t* data;
      size_t size;
      st = read_compressed(doc, prim, &mp, &data, &size);
      if (!st.ok) return Status::Error(where(m, p) + ": " + st.message);
      st = decode_stream(data, size, mp.indices, mp.base, mp.vertex_count, uint32_t(prim["targets"].size()),
                         &mp.targets);
    } else {
      st = read_morph(doc, prim, &mp);
    }
    if (!st.ok) return Status::Error(where(m, p) + ": " + st.message);
    f.vertex_count = mp.vertex_count;
    f.target_count = mp.target_count();
    f.base = std::move(mp.base);
    f.targets = std::move(mp.targets);
    out->push_back(std::move(f));
    return Status::Ok();
  });
}

}  // namespace gltf
}  // namespace dmc
