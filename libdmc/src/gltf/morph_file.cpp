#include "morph_file.h"

#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <set>

#include "accessor.h"

namespace dmc {
namespace gltf {

const char* const kTargetSemantics[3] = {"POSITION", "NORMAL", "TANGENT"};

std::string where(int m, int p) {
  return "mesh " + std::to_string(m) + " primitive " + std::to_string(p);
}

bool has_position_targets(const Json& prim) {
  for (const Json& t : member(prim, "targets"))
    if (t.is_object() && t.contains("POSITION")) return true;
  return false;
}

bool is_compressed(const Json& prim) {
  const Json& e = member(prim, "extensions");
  return e.is_object() && e.contains(kExtension);
}

std::vector<int> stream_views(const Json& prim, const std::string& semantic) {
  std::vector<int> out;
  if (!is_compressed(prim)) return out;
  const Json& ext = prim["extensions"][kExtension];
  if (!ext.is_object()) return out;
  auto add = [&](const Json& v) {
    if (v.is_number_integer()) out.push_back(v.get<int>());
    else if (v.is_array())
      for (const Json& e : v) out.push_back(e.is_number_integer() ? e.get<int>() : -1);
    else out.push_back(-1);
  };
  if (semantic == "POSITION") {
    if (!ext.contains("bufferView")) return out;
    add(ext["bufferView"]);
    if (ext.contains("chunks")) add(ext["chunks"]);
    return out;
  }
  const Json& attrs = member(ext, "attributes");
  if (attrs.is_object() && attrs.contains(semantic)) add(attrs[semantic]);
  return out;
}

int stream_view(const Json& prim, const std::string& semantic) {
  std::vector<int> v = stream_views(prim, semantic);
  return v.empty() ? -1 : v[0];
}

Status decode_streams(const Document& doc, const Json& prim, const std::string& semantic,
                      const std::vector<uint32_t>& triangles, const std::vector<float>& base, uint32_t V, uint32_t T,
                      std::vector<float>* out) {
  std::vector<int> views = stream_views(prim, semantic);
  if (views.empty()) return Status::Error(std::string(kExtension) + " has no " + semantic + " stream");
  out->assign(size_t(T) * V * 3, 0.0f);
  uint32_t first = 0;
  for (int view : views) {
    const uint8_t* data;
    size_t size;
    Status st = buffer_view_bytes(doc, view, &data, &size);
    if (!st.ok) return st;
    dmc_info info;
    const char* detail = nullptr;
    dmc_result r = dmc_read_info(data, size, nullptr, &info, &detail);
    if (r != DMC_OK)
      return Status::Error(std::string("dmc stream: ") + dmc_result_string(r) + ": " + (detail ? detail : ""));
    if (info.target_count > T - first)
      return Status::Error(semantic + " streams hold more targets than the primitive has");
    st = decode_stream(data, size, triangles, base, V, info.target_count, out->data() + size_t(first) * V * 3);
    if (!st.ok) return st;
    first += info.target_count;
  }
  if (first != T)
    return Status::Error(semantic + " streams hold " + std::to_string(first) + " targets, the primitive has " +
                         std::to_string(T));
  return Status::Ok();
}

Status read_target_attribute(const Document& doc, const Json& prim, const std::string& semantic, uint32_t V,
                             std::vector<float>* out, bool* present) {
  const Json& targets = member(prim, "targets");
  out->clear();  // stays empty when no target has |semantic|
  *present = false;
  for (size_t k = 0; k < targets.size(); ++k) {
    if (!targets[k].is_object() || !targets[k].contains(semantic)) continue;
    if (!*present) out->assign(targets.size() * size_t(V) * 3, 0.0f);
    *present = true;
    int acc = targets[k][semantic].get<int>();
    AccessorInfo info;
    Status st = accessor_info(doc, acc, &info);
    if (!st.ok) return st;
    if (info.count != int64_t(V))
      return Status::Error("target " + std::to_string(k) + " " + semantic + " has " + std::to_string(info.count) +
                           " values, the base has " + std::to_string(V) + " vertices");
    if (!info.has_data) continue;  // zeros, or data a dmc stream supplies
    std::vector<float> t;
    st = read_floats(doc, acc, 3, &t);
    if (!st.ok) return Status::Error("target " + std::to_string(k) + " " + semantic + ": " + st.message);
    for (float f : t)
      if (!std::isfinite(f)) return Status::Error("target " + std::to_string(k) + " " + semantic + " contains NaN or infinity");
    std::copy(t.begin(), t.end(), out->begin() + long(k * size_t(V) * 3));
  }
  return Status::Ok();
}

namespace {

// The shortest decimal that reads back as the same float32, as a JSON number.
Json short_float(float f) {
  char buf[32];
  auto res = std::to_chars(buf, buf + sizeof(buf), f);
  return Json::parse(std::string(buf, res.ptr), nullptr, false);
}

// World matrices (column-major) of the nodes, by walking the node tree.
std::vector<std::vector<double>> world_matrices(const Json& root) {
  const Json& nodes = member(root, "nodes");
  std::vector<std::vector<double>> local(nodes.size(), std::vector<double>(16, 0.0)), world;
  for (size_t i = 0; i < nodes.size(); ++i) node_local_matrix(nodes[i], local[i].data());
  std::vector<int> parent(nodes.size(), -1);
  for (size_t i = 0; i < nodes.size(); ++i)
    for (const Json& c : member(nodes[i], "children"))
      if (c.is_number_integer() && c.get<size_t>() < nodes.size()) parent[c.get<size_t>()] = int(i);
  world.resize(nodes.size());
  for (size_t i = 0; i < nodes.size(); ++i) {
    std::vector<double> m = local[i];
    int depth = 0;
    for (int p = parent[i]; p >= 0 && depth < 1000; p = parent[size_t(p)], ++depth) {
      std::vector<double> out(16, 0.0);
      const std::vector<double>& a = local[size_t(p)];
      for (int c = 0; c < 4; ++c)
        for (int rr = 0; rr < 4; ++rr)
          for (int k = 0; k < 4; ++k) out[size_t(c * 4 + rr)] += a[size_t(k * 4 + rr)] * m[size_t(c * 4 + k)];
      m = out;
    }
    world[i] = m;
  }
  return world;
}

}  // namespace

void node_local_matrix(const Json& n, double* m) {
  const Json& mat = member(n, "matrix");
  if (mat.size() == 16) {
    for (size_t k = 0; k < 16; ++k) m[k] = mat[k].get<double>();
    return;
  }
  double t[3] = {0, 0, 0}, q[4] = {0, 0, 0, 1}, s[3] = {1, 1, 1};
  const Json &jt = member(n, "translation"), &jq = member(n, "rotation"), &js = member(n, "scale");
  for (size_t k = 0; k < 3 && jt.size() == 3; ++k) t[k] = jt[k].get<double>();
  for (size_t k = 0; k < 4 && jq.size() == 4; ++k) q[k] = jq[k].get<double>();
  for (size_t k = 0; k < 3 && js.size() == 3; ++k) s[k] = js[k].get<double>();
  const double x = q[0], y = q[1], z = q[2], w = q[3];
  const double r[9] = {1 - 2 * (y * y + z * z), 2 * (x * y + z * w),     2 * (x * z - y * w),
                       2 * (x * y - z * w),     1 - 2 * (x * x + z * z), 2 * (y * z + x * w),
                       2 * (x * z + y * w),     2 * (y * z - x * w),     1 - 2 * (x * x + y * y)};
  for (int c = 0; c < 3; ++c) {
    for (int rr = 0; rr < 3; ++rr) m[c * 4 + rr] = r[c * 3 + rr] * s[c];
    m[c * 4 + 3] = 0;
  }
  for (int k = 0; k < 3; ++k) m[12 + k] = t[k];
  m[15] = 1;
}

void set_target_data(Document* doc, Json& acc, const float* t, uint32_t V) {
  acc.erase("bufferView");
  acc.erase("byteOffset");
  acc.erase("sparse");
  // A vertex is left out only if all its values are +0 (bits, so that -0
  // survives): what loaders rebuild is exactly the data.
  std::vector<uint32_t> moved;
  for (uint32_t v = 0; v < V; ++v) {
    uint32_t bits[3];
    std::memcpy(bits, t + 3 * size_t(v), 12);
    if (bits[0] | bits[1] | bits[2]) moved.push_back(v);
  }
  const bool wide = V > 65536;
  const uint64_t sparse_bytes = moved.size() * ((wide ? 4 : 2) + 12) + 96, dense_bytes = uint64_t(V) * 12;
  if (sparse_bytes >= dense_bytes) {
    std::vector<uint8_t> bytes(dense_bytes);
    std::memcpy(bytes.data(), t, bytes.size());
    acc["bufferView"] = add_buffer_view(doc, bytes);
    return;
  }
  acc["componentType"] = 5126;  // a sparse accessor without a bufferView starts from zeros
  std::vector<uint8_t> idx, val(moved.size() * 12);
  for (size_t i = 0; i < moved.size(); ++i) {
    for (int b = 0; b < (wide ? 4 : 2); ++b) idx.push_back(uint8_t(moved[i] >> (8 * b)));
    std::memcpy(val.data() + 12 * i, t + 3 * size_t(moved[i]), 12);
  }
  if (moved.empty()) return;  // all zeros: count and no data say it
  acc["sparse"] = {{"count", moved.size()},
                   {"indices", {{"bufferView", add_buffer_view(doc, idx)}, {"componentType", wide ? 5125 : 5123}}},
                   {"values", {{"bufferView", add_buffer_view(doc, val)}}}};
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
                     const std::vector<float>& base, uint32_t V, uint32_t T, float* out) {
  dmc_info info;
  const char* detail = nullptr;
  dmc_result r = dmc_read_info(data, size, nullptr, &info, &detail);
  if (r != DMC_OK)
    return Status::Error(std::string("dmc stream: ") + dmc_result_string(r) + ": " + (detail ? detail : ""));
  if (info.vertex_count != V || info.target_count != T)
    return Status::Error("dmc stream is for " + std::to_string(info.vertex_count) + " vertices and " +
                         std::to_string(info.target_count) + " targets, the primitive has " +
                         std::to_string(V) + " and " + std::to_string(T));
  dmc_decode_params p = {};
  p.indices = tris.data();
  p.index_count = tris.size();
  p.base_positions = base.data();
  p.targets = out;
  p.target_floats = info.output_floats;
  r = dmc_decode(data, size, &p);
  if (r != DMC_OK)
    return Status::Error(std::string("dmc stream: ") + dmc_result_string(r) + ": " +
                         (p.error_detail ? p.error_detail : ""));
  return Status::Ok();
}

Status find_streams(const Document& doc, std::vector<StreamRef>* out) {
  return for_each_primitive(doc.json, [&](int m, int p, const Json& prim) {
    if (!is_compressed(prim)) return Status::Ok();
    for (const char* sem : kTargetSemantics) {
      std::vector<int> views = stream_views(prim, sem);
      if (views.empty() && std::string(sem) == "POSITION")
        return Status::Error(where(m, p) + ": " + kExtension + " has no bufferView");
      for (size_t c = 0; c < views.size(); ++c) {
        StreamRef ref;
        ref.mesh = m;
        ref.primitive = p;
        ref.semantic = sem;
        ref.chunk = uint32_t(c);
        Status st = buffer_view_bytes(doc, views[c], &ref.data, &ref.size);
        if (!st.ok) return Status::Error(where(m, p) + ": " + st.message);
        out->push_back(ref);
      }
    }
    return Status::Ok();
  });
}

namespace {

std::vector<uint8_t> pack_values(const std::vector<double>& v, int type) {
  std::vector<uint8_t> out;
  for (double x : v) {
    switch (type) {
      case 5120: out.push_back(uint8_t(int8_t(x))); break;
      case 5121: out.push_back(uint8_t(x)); break;
      case 5122: { int16_t s = int16_t(x); out.push_back(uint8_t(s)); out.push_back(uint8_t(uint16_t(s) >> 8)); break; }
      case 5123: { uint16_t s = uint16_t(x); out.push_back(uint8_t(s)); out.push_back(uint8_t(s >> 8)); break; }
      case 5125: { uint32_t s = uint32_t(x); for (int i = 0; i < 4; ++i) out.push_back(uint8_t(s >> (8 * i))); break; }
      default: { float f = float(x); uint8_t b[4]; std::memcpy(b, &f, 4); out.insert(out.end(), b, b + 4); break; }
    }
  }
  while (out.size() % 4) out.push_back(0);
  return out;
}

// Writes a Draco primitive's decoded base into plain accessors.
Status expand_draco_primitive(Document* doc, Json& prim) {
  BaseMesh base;
  Status st = read_base_mesh(*doc, prim, &base);
  if (!st.ok) return st;
  Json& accessors = doc->json["accessors"];
  std::set<size_t> written;
  for (auto it = prim["attributes"].begin(); it != prim["attributes"].end(); ++it) {
    const VertexAttribute* a = base.find(it.key());
    if (!a) continue;
    if (!it->is_number_integer() || it->get<int64_t>() < 0 || it->get<uint64_t>() >= accessors.size())
      return Status::Error(it.key() + " names no accessor");
    size_t index = it->get<size_t>();
    const bool in_draco = member(member(member(prim, "extensions"), kDraco), "attributes").contains(it.key());
    if (!in_draco && accessors[index].contains("bufferView")) continue;  // plain data, kept
    // An accessor this primitive names twice, or one that already holds
    // other data, gets a copy per use: one set of bytes cannot be both.
    if (written.count(index) || accessors[index].contains("bufferView")) {
      accessors.push_back(accessors[index]);
      index = accessors.size() - 1;
      *it = index;
    }
    written.insert(index);
    // The accessor must describe the bytes written, which are Draco's, not
    // whatever the input's accessor claimed.
    Json& acc = accessors[index];
    if (!describe_attribute(acc, it.key(), *a, base.vertex_count))
      return Status::Error(it.key() + ": Draco attribute with " + std::to_string(a->components) + " components");
    acc["bufferView"] = add_buffer_view(doc, pack_values(a->values, a->component_type));
  }
  std::vector<double> idx(base.triangles.begin(), base.triangles.end());
  int type = base.vertex_count <= 65535 ? 5123 : 5125;
  Json ia = {{"bufferView", add_buffer_view(doc, pack_values(idx, type))}, {"componentType", type},
             {"count", idx.size()}, {"type", "SCALAR"}};
  if (prim.contains("indices")) {
    const Json& ref = prim["indices"];
    if (!ref.is_number_integer() || ref.get<int64_t>() < 0 || ref.get<uint64_t>() >= accessors.size())
      return Status::Error("indices name no accessor");
    if (written.count(ref.get<size_t>())) {
      accessors.push_back(ia);
      prim["indices"] = accessors.size() - 1;
    } else {
      accessors[ref.get<size_t>()] = ia;
    }
  } else {
    accessors.push_back(ia);
    prim["indices"] = accessors.size() - 1;
  }
  prim["mode"] = 4;
  prim["extensions"].erase(kDraco);
  if (prim["extensions"].empty()) prim.erase("extensions");
  return Status::Ok();
}

}  // namespace

Status decode_document(Document* doc, bool expand_draco) {
  std::vector<std::pair<int, int>> todo, draco;
  Status st = for_each_primitive(doc->json, [&](int m, int p, const Json& prim) {
    if (is_compressed(prim)) todo.emplace_back(m, p);
    const Json& e = member(prim, "extensions");
    if (expand_draco && e.is_object() && e.contains(kDraco)) draco.emplace_back(m, p);
    return Status::Ok();
  });
  if (!st.ok) return st;
  for (auto [m, p] : todo) {
    Json& prim = doc->json["meshes"][size_t(m)]["primitives"][size_t(p)];
    BaseMesh base;
    st = read_base_mesh(*doc, prim, &base);
    if (!st.ok) return Status::Error(where(m, p) + ": " + st.message);
    std::vector<float> positions = base.positions();
    Json& targets = prim["targets"];
    for (const char* sem : kTargetSemantics) {
      if (stream_views(prim, sem).empty()) continue;
      std::vector<float> decoded;
      st = decode_streams(*doc, prim, sem, base.triangles, positions, base.vertex_count, uint32_t(targets.size()),
                          &decoded);
      if (!st.ok) return Status::Error(where(m, p) + ": " + st.message);
      const size_t stride = size_t(base.vertex_count) * 3;
      for (size_t k = 0; k < targets.size(); ++k) {
        if (!targets[k].contains(sem)) continue;
        // A fresh accessor per target: compressed targets may share one.
        const Json& accessors = member(doc->json, "accessors");
        const Json& ref = targets[k][sem];
        if (!ref.is_number_integer() || ref.get<int64_t>() < 0 || ref.get<uint64_t>() >= accessors.size())
          return Status::Error(where(m, p) + ": target " + std::to_string(k) + " " + sem + " names no accessor");
        Json acc = accessors[ref.get<size_t>()];
        set_target_data(doc, acc, decoded.data() + k * stride, base.vertex_count);
        acc.erase("normalized");
        acc["componentType"] = 5126;
        acc["type"] = "VEC3";
        acc["count"] = base.vertex_count;
        set_bounds(acc, decoded.data() + k * stride, base.vertex_count);
        doc->json["accessors"].push_back(acc);
        targets[k][sem] = doc->json["accessors"].size() - 1;
      }
    }
    prim["extensions"].erase(kExtension);
    if (prim["extensions"].empty()) prim.erase("extensions");
  }
  drop_extension_if_unused(&doc->json, kExtension);
  if (!todo.empty()) drop_unreferenced_accessors(doc->json);
  for (auto [m, p] : draco) {
    st = expand_draco_primitive(doc, doc->json["meshes"][size_t(m)]["primitives"][size_t(p)]);
    if (!st.ok) return Status::Error(where(m, p) + ": " + st.message);
  }
  drop_extension_if_unused(&doc->json, kDraco);
  return Status::Ok();
}

Status extract_frames(const Document& doc, std::vector<MorphFrames>* out) {
  std::vector<std::vector<double>> world = world_matrices(doc.json);
  const Json& nodes = member(doc.json, "nodes");
  return for_each_primitive(doc.json, [&](int m, int p, const Json& prim) {
    if (!has_position_targets(prim)) return Status::Ok();
    MorphFrames f;
    f.mesh = m;
    f.primitive = p;
    BaseMesh base;
    Status st = read_base_mesh(doc, prim, &base);
    if (!st.ok) return Status::Error(where(m, p) + ": " + st.message);
    f.vertex_count = base.vertex_count;
    f.base = base.positions();
    f.triangles = base.triangles;
    f.target_count = uint32_t(prim["targets"].size());
    if (!stream_views(prim, "POSITION").empty()) {
      st = decode_streams(doc, prim, "POSITION", base.triangles, f.base, f.vertex_count, f.target_count, &f.targets);
    } else {
      bool present;
      st = read_target_attribute(doc, prim, "POSITION", f.vertex_count, &f.targets, &present);
      if (st.ok && !present) f.targets.assign(size_t(f.target_count) * f.vertex_count * 3, 0.0f);
    }
    if (!st.ok) return Status::Error(where(m, p) + ": " + st.message);
    for (size_t n = 0; n < nodes.size(); ++n)
      if (nodes[n].value("mesh", -1) == m) {
        for (int k = 0; k < 16; ++k) f.transform[k] = world[n][size_t(k)];
        break;
      }
    out->push_back(std::move(f));
    return Status::Ok();
  });
}

}  // namespace gltf
}  // namespace dmc
