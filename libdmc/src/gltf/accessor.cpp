#include "accessor.h"

#include <cmath>
#include <cstring>

namespace dmc {
namespace gltf {

namespace {

int components_of(const std::string& type) {
  if (type == "SCALAR") return 1;
  if (type == "VEC2") return 2;
  if (type == "VEC3") return 3;
  if (type == "VEC4") return 4;
  if (type == "MAT2") return 4;
  if (type == "MAT3") return 9;
  if (type == "MAT4") return 16;
  return 0;
}

int size_of(int component_type) {
  switch (component_type) {
    case 5120: case 5121: return 1;
    case 5122: case 5123: return 2;
    case 5125: case 5126: return 4;
  }
  return 0;
}

double load_component(const uint8_t* p, int type, bool normalized) {
  switch (type) {
    case 5120: { int8_t v; std::memcpy(&v, p, 1); return normalized ? std::fmax(v / 127.0, -1.0) : v; }
    case 5121: return normalized ? p[0] / 255.0 : p[0];
    case 5122: { int16_t v; std::memcpy(&v, p, 2); return normalized ? std::fmax(v / 32767.0, -1.0) : v; }
    case 5123: { uint16_t v; std::memcpy(&v, p, 2); return normalized ? v / 65535.0 : v; }
    case 5125: { uint32_t v; std::memcpy(&v, p, 4); return v; }
    case 5126: { float v; std::memcpy(&v, p, 4); return v; }
  }
  return 0;
}

std::string name(int index) { return "accessor " + std::to_string(index); }

// Reads |count| elements of |ncomp| components from a bufferView.
Status read_elements(const Document& doc, int view, int64_t offset, int64_t count, int ncomp,
                     int ctype, bool normalized, const std::string& what, std::vector<double>* out) {
  const uint8_t* data;
  size_t size;
  Status st = buffer_view_bytes(doc, view, &data, &size);
  if (!st.ok) return Status::Error(what + ": " + st.message);
  const Json& v = doc.json["bufferViews"][size_t(view)];
  int64_t elem = int64_t(size_of(ctype)) * ncomp;
  int64_t stride = v.value("byteStride", int64_t(0));
  if (stride == 0) stride = elem;
  if (stride < elem || offset < 0) return Status::Error(what + ": bad byteStride or byteOffset");
  if (count > 0 && uint64_t(offset) + uint64_t(stride) * uint64_t(count - 1) + uint64_t(elem) > size)
    return Status::Error(what + ": data runs past the end of its bufferView");
  out->resize(size_t(count) * ncomp);
  for (int64_t i = 0; i < count; ++i)
    for (int c = 0; c < ncomp; ++c)
      (*out)[size_t(i) * ncomp + c] =
          load_component(data + offset + i * stride + c * size_of(ctype), ctype, normalized);
  return Status::Ok();
}

Status read_doubles(const Document& doc, int index, int components, std::vector<double>* out,
                    bool apply_normalized = true) {
  AccessorInfo info;
  Status st = accessor_info(doc, index, &info);
  if (!st.ok) return st;
  if (info.components != components)
    return Status::Error(name(index) + ": expected " + std::to_string(components) +
                         " components, found " + std::to_string(info.components));
  const Json& a = doc.json["accessors"][size_t(index)];
  out->assign(size_t(info.count) * components, 0.0);
  if (a.contains("bufferView")) {
    st = read_elements(doc, a["bufferView"].get<int>(), a.value("byteOffset", int64_t(0)), info.count,
                       components, info.component_type, info.normalized && apply_normalized, name(index), out);
    if (!st.ok) return st;
  }
  if (a.contains("sparse")) {
    const Json& sp = a["sparse"];
    int64_t n = sp.value("count", int64_t(-1));
    if (n < 1 || n > info.count || !sp.contains("indices") || !sp.contains("values"))
      return Status::Error(name(index) + ": malformed sparse");
    const Json& si = sp["indices"];
    const Json& sv = sp["values"];
    std::vector<double> idx, val;
    st = read_elements(doc, si.value("bufferView", -1), si.value("byteOffset", int64_t(0)), n, 1,
                       si.value("componentType", 0), false, name(index) + " sparse indices", &idx);
    if (!st.ok) return st;
    st = read_elements(doc, sv.value("bufferView", -1), sv.value("byteOffset", int64_t(0)), n,
                       components, info.component_type, info.normalized && apply_normalized,
                       name(index) + " sparse values", &val);
    if (!st.ok) return st;
    for (int64_t i = 0; i < n; ++i) {
      double e = idx[size_t(i)];
      if (e < 0 || e >= double(info.count))
        return Status::Error(name(index) + ": sparse index out of range");
      for (int c = 0; c < components; ++c)
        (*out)[size_t(e) * components + c] = val[size_t(i) * components + c];
    }
  }
  return Status::Ok();
}

}  // namespace

Status accessor_info(const Document& doc, int index, AccessorInfo* info) {
  const Json& list = member(doc.json, "accessors");
  if (index < 0 || size_t(index) >= list.size()) return Status::Error(name(index) + " does not exist");
  const Json& a = list[size_t(index)];
  if (!a.is_object()) return Status::Error(name(index) + " is not an object");
  info->count = a.value("count", int64_t(-1));
  info->components = components_of(a.value("type", std::string()));
  info->component_type = a.value("componentType", 0);
  info->normalized = a.value("normalized", false);
  info->has_data = a.contains("bufferView") || a.contains("sparse");
  if (info->count < 0 || info->count > (int64_t(1) << 31))
    return Status::Error(name(index) + ": bad count");
  if (!info->components) return Status::Error(name(index) + ": unknown type");
  if (!size_of(info->component_type)) return Status::Error(name(index) + ": unknown componentType");
  return Status::Ok();
}

Status read_floats(const Document& doc, int index, int components, std::vector<float>* out) {
  std::vector<double> d;
  Status st = read_doubles(doc, index, components, &d);
  if (!st.ok) return st;
  out->resize(d.size());
  for (size_t i = 0; i < d.size(); ++i) (*out)[i] = float(d[i]);
  return Status::Ok();
}

Status read_raw_values(const Document& doc, int index, int components, std::vector<double>* out) {
  return read_doubles(doc, index, components, out, false);
}

Status read_indices(const Document& doc, int index, std::vector<uint32_t>* out) {
  AccessorInfo info;
  Status st = accessor_info(doc, index, &info);
  if (!st.ok) return st;
  if (info.components != 1 ||
      (info.component_type != 5121 && info.component_type != 5123 && info.component_type != 5125))
    return Status::Error(name(index) + ": indices must be unsigned scalars");
  std::vector<double> d;
  st = read_doubles(doc, index, 1, &d);
  if (!st.ok) return st;
  out->resize(d.size());
  for (size_t i = 0; i < d.size(); ++i) (*out)[i] = uint32_t(d[i]);
  return Status::Ok();
}

Status primitive_triangles(const Document& doc, const Json& prim, uint32_t vertex_count,
                           std::vector<uint32_t>* out) {
  std::vector<uint32_t> idx;
  if (prim.contains("indices")) {
    Status st = read_indices(doc, prim["indices"].get<int>(), &idx);
    if (!st.ok) return st;
    for (uint32_t i : idx)
      if (i >= vertex_count)
        return Status::Error("index " + std::to_string(i) + " out of range for " +
                             std::to_string(vertex_count) + " vertices");
  } else {
    idx.resize(vertex_count);
    for (uint32_t i = 0; i < vertex_count; ++i) idx[i] = i;
  }
  int mode = prim.value("mode", 4);
  out->clear();
  switch (mode) {
    case 0: case 1: case 2: case 3:  // points and lines carry no triangles
      return Status::Ok();
    case 4:
      if (idx.size() % 3) return Status::Error("triangle index count is not a multiple of 3");
      *out = std::move(idx);
      return Status::Ok();
    case 5:  // TRIANGLE_STRIP: {v_i, v_{i+1+i%2}, v_{i+2-i%2}}
      for (size_t i = 0; i + 2 < idx.size(); ++i)
        out->insert(out->end(), {idx[i], idx[i + 1 + i % 2], idx[i + 2 - i % 2]});
      return Status::Ok();
    case 6:  // TRIANGLE_FAN: {v_{i+1}, v_{i+2}, v_0}
      for (size_t i = 0; i + 2 < idx.size(); ++i)
        out->insert(out->end(), {idx[i + 1], idx[i + 2], idx[0]});
      return Status::Ok();
  }
  return Status::Error("primitive mode " + std::to_string(mode) + " is not a glTF mode");
}

}  // namespace gltf
}  // namespace dmc
