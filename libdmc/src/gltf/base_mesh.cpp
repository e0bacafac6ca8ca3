#include "base_mesh.h"

#include <draco/compression/decode.h>
#include <draco/compression/encode.h>
#include <draco/compression/expert_encode.h>
#include <draco/mesh/mesh.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "accessor.h"

namespace dmc {
namespace gltf {

namespace {

draco::DataType draco_type(int component_type) {
  switch (component_type) {
    case 5120: return draco::DT_INT8;
    case 5121: return draco::DT_UINT8;
    case 5122: return draco::DT_INT16;
    case 5123: return draco::DT_UINT16;
    case 5125: return draco::DT_UINT32;
  }
  return draco::DT_FLOAT32;
}

int gltf_type(draco::DataType t) {
  switch (t) {
    case draco::DT_INT8: return 5120;
    case draco::DT_UINT8: return 5121;
    case draco::DT_INT16: return 5122;
    case draco::DT_UINT16: return 5123;
    case draco::DT_UINT32: return 5125;
    default: return 5126;
  }
}

draco::GeometryAttribute::Type draco_semantic(const std::string& s) {
  if (s == "POSITION") return draco::GeometryAttribute::POSITION;
  if (s == "NORMAL") return draco::GeometryAttribute::NORMAL;
  if (s.rfind("TEXCOORD_", 0) == 0) return draco::GeometryAttribute::TEX_COORD;
  if (s.rfind("COLOR_", 0) == 0) return draco::GeometryAttribute::COLOR;
  return draco::GeometryAttribute::GENERIC;
}

// Float attributes are re-expressed as floats (normalized integers scaled as
// glTF defines); integer attributes (JOINTS, normalized colours or weights)
// travel as the same integers, losslessly.
bool stays_integer(const VertexAttribute& a) {
  if (a.component_type == 5126) return false;
  const std::string& s = a.semantic;
  return s.rfind("JOINTS_", 0) == 0 || s.rfind("WEIGHTS_", 0) == 0 || s.rfind("COLOR_", 0) == 0 ||
         s[0] == '_';
}

double normalized_value(double v, int type) {
  switch (type) {
    case 5120: return std::max(v / 127.0, -1.0);
    case 5121: return v / 255.0;
    case 5122: return std::max(v / 32767.0, -1.0);
    case 5123: return v / 65535.0;
  }
  return v;
}

template <typename T>
void put_values(draco::PointAttribute* att, const VertexAttribute& a, uint32_t V) {
  std::vector<T> tmp(size_t(a.components));
  for (uint32_t v = 0; v < V; ++v) {
    for (int c = 0; c < a.components; ++c) tmp[size_t(c)] = T(a.values[size_t(v) * a.components + c]);
    att->SetAttributeValue(draco::AttributeValueIndex(v), tmp.data());
  }
}

template <typename T>
void get_values(const draco::PointAttribute* att, uint32_t V, int n, std::vector<double>* out) {
  out->resize(size_t(V) * n);
  T tmp[16];
  for (uint32_t v = 0; v < V; ++v) {
    att->GetValue(att->mapped_index(draco::PointIndex(v)), tmp);
    for (int c = 0; c < n; ++c) (*out)[size_t(v) * n + c] = double(tmp[c]);
  }
}

Status read_draco_attribute(const draco::PointAttribute* att, uint32_t V, VertexAttribute* a) {
  int n = att->num_components();
  if (n < 1 || n > 16) return Status::Error("Draco attribute with " + std::to_string(n) + " components");
  a->components = n;
  switch (att->data_type()) {
    case draco::DT_INT8: get_values<int8_t>(att, V, n, &a->values); break;
    case draco::DT_UINT8: get_values<uint8_t>(att, V, n, &a->values); break;
    case draco::DT_INT16: get_values<int16_t>(att, V, n, &a->values); break;
    case draco::DT_UINT16: get_values<uint16_t>(att, V, n, &a->values); break;
    case draco::DT_UINT32: get_values<uint32_t>(att, V, n, &a->values); break;
    case draco::DT_FLOAT32: get_values<float>(att, V, n, &a->values); break;
    default: return Status::Error("unsupported Draco attribute data type");
  }
  a->component_type = gltf_type(att->data_type());
  return Status::Ok();
}

struct BuiltMesh {
  draco::Mesh mesh;
  std::vector<int> att_ids;  // per input attribute
};

void build(const BaseMesh& in, bool with_index, BuiltMesh* out) {
  draco::Mesh& m = out->mesh;
  const uint32_t V = in.vertex_count;
  m.set_num_points(V);
  for (const VertexAttribute& a : in.attributes) {
    bool integer = stays_integer(a);
    draco::DataType dt = integer ? draco_type(a.component_type) : draco::DT_FLOAT32;
    draco::GeometryAttribute ga;
    ga.Init(draco_semantic(a.semantic), nullptr, int8_t(a.components), dt, false,
            int64_t(draco::DataTypeLength(dt)) * a.components, 0);
    int id = m.AddAttribute(ga, true, V);
    draco::PointAttribute* att = m.attribute(id);
    if (integer) {
      switch (dt) {
        case draco::DT_INT8: put_values<int8_t>(att, a, V); break;
        case draco::DT_UINT8: put_values<uint8_t>(att, a, V); break;
        case draco::DT_INT16: put_values<int16_t>(att, a, V); break;
        case draco::DT_UINT16: put_values<uint16_t>(att, a, V); break;
        default: put_values<uint32_t>(att, a, V); break;
      }
    } else {
      VertexAttribute f = a;
      if (a.normalized)
        for (double& v : f.values) v = normalized_value(v, a.component_type);
      put_values<float>(att, f, V);
    }
    out->att_ids.push_back(id);
  }
  if (with_index) {
    draco::GeometryAttribute gi;
    gi.Init(draco::GeometryAttribute::GENERIC, nullptr, 1, draco::DT_UINT32, false, 4, 0);
    int id = m.AddAttribute(gi, true, V);
    for (uint32_t v = 0; v < V; ++v) m.attribute(id)->SetAttributeValue(draco::AttributeValueIndex(v), &v);
  }
  for (size_t t = 0; t + 2 < in.triangles.size(); t += 3) {
    draco::Mesh::Face f;
    for (int k = 0; k < 3; ++k) f[k] = draco::PointIndex(in.triangles[t + k]);
    m.AddFace(f);
  }
}

int bits_for(const VertexAttribute& a, const DracoSettings& s) {
  if (stays_integer(a)) return 0;
  switch (draco_semantic(a.semantic)) {
    case draco::GeometryAttribute::POSITION: return s.position_bits;
    case draco::GeometryAttribute::NORMAL: return s.normal_bits;
    case draco::GeometryAttribute::TEX_COORD: return s.texcoord_bits;
    case draco::GeometryAttribute::COLOR: return s.color_bits;
    default: return a.semantic == "TANGENT" ? s.normal_bits : s.generic_bits;
  }
}

Status encode_built(BuiltMesh& b, const BaseMesh& in, const DracoSettings& s, std::vector<uint8_t>* bytes) {
  draco::ExpertEncoder enc(b.mesh);
  for (size_t i = 0; i < in.attributes.size(); ++i) {
    int bits = bits_for(in.attributes[i], s);
    if (bits > 0) enc.SetAttributeQuantization(b.att_ids[i], bits);
  }
  enc.SetSpeedOptions(s.encode_speed, s.decode_speed);
  enc.SetEncodingMethod(draco::MESH_EDGEBREAKER_ENCODING);
  // Pinned, so the probe (with an extra attribute) traverses like the final
  // encode: Draco otherwise picks the submethod from the attribute count.
  enc.SetEncodingSubmethod(s.valence ? draco::MESH_EDGEBREAKER_VALENCE_ENCODING
                                     : draco::MESH_EDGEBREAKER_STANDARD_ENCODING);
  draco::EncoderBuffer buf;
  draco::Status st = enc.EncodeToBuffer(&buf);
  if (!st.ok()) return Status::Error(std::string("Draco encoding failed: ") + st.error_msg());
  bytes->assign(buf.data(), buf.data() + buf.size());
  return Status::Ok();
}

Status decode_mesh(const uint8_t* data, size_t size, std::unique_ptr<draco::Mesh>* out) {
  draco::DecoderBuffer db;
  db.Init(reinterpret_cast<const char*>(data), size);
  draco::Decoder dec;
  auto res = dec.DecodeMeshFromBuffer(&db);
  if (!res.ok()) return Status::Error(std::string("Draco decoding failed: ") + res.status().error_msg());
  *out = std::move(res).value();
  return Status::Ok();
}

void read_faces(const draco::Mesh& m, std::vector<uint32_t>* tris) {
  tris->resize(size_t(m.num_faces()) * 3);
  for (uint32_t f = 0; f < m.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) (*tris)[size_t(f) * 3 + k] = m.face(draco::FaceIndex(f))[k].value();
}

}  // namespace

const VertexAttribute* BaseMesh::find(const std::string& semantic) const {
  for (const VertexAttribute& a : attributes)
    if (a.semantic == semantic) return &a;
  return nullptr;
}

std::vector<float> BaseMesh::positions() const {
  const VertexAttribute* p = find("POSITION");
  std::vector<float> out(size_t(vertex_count) * 3, 0.0f);
  if (!p || p->components != 3 || p->values.size() < out.size()) return out;
  for (size_t i = 0; i < out.size(); ++i)
    out[i] = float(p->normalized ? normalized_value(p->values[i], p->component_type) : p->values[i]);
  return out;
}

double position_range(const BaseMesh& mesh) {
  std::vector<float> p = mesh.positions();
  double range = 0;
  for (int a = 0; a < 3; ++a) {
    double lo = 1e300, hi = -1e300;
    for (size_t v = 0; v < mesh.vertex_count; ++v) {
      lo = std::min(lo, double(p[3 * v + a]));
      hi = std::max(hi, double(p[3 * v + a]));
    }
    if (mesh.vertex_count) range = std::max(range, hi - lo);
  }
  return range;
}

Status decode_draco(const uint8_t* data, size_t size, const Json& ids, BaseMesh* out) {
  std::unique_ptr<draco::Mesh> m;
  Status st = decode_mesh(data, size, &m);
  if (!st.ok) return st;
  out->vertex_count = m->num_points();
  read_faces(*m, &out->triangles);
  out->attributes.clear();
  for (auto it = ids.begin(); it != ids.end(); ++it) {
    if (!it->is_number_integer()) return Status::Error("Draco attribute id is not an integer");
    int att_id = m->GetAttributeIdByUniqueId(uint32_t(it->get<int64_t>()));
    if (att_id < 0) return Status::Error("Draco buffer lacks attribute " + it.key());
    VertexAttribute a;
    a.semantic = it.key();
    st = read_draco_attribute(m->attribute(att_id), out->vertex_count, &a);
    if (!st.ok) return st;
    out->attributes.push_back(std::move(a));
  }
  return Status::Ok();
}

bool describe_attribute(Json& acc, const std::string& semantic, const VertexAttribute& a, uint32_t vertex_count) {
  static const char* kTypes[] = {"SCALAR", "VEC2", "VEC3", "VEC4"};
  if (a.components < 1 || a.components > 4) return false;
  acc.erase("bufferView");
  acc.erase("byteOffset");
  acc.erase("sparse");
  acc["count"] = vertex_count;
  acc["componentType"] = a.component_type;
  acc["type"] = kTypes[a.components - 1];
  if (a.normalized) acc["normalized"] = true;
  else acc.erase("normalized");
  if (acc.contains("min") || acc.contains("max") || semantic == "POSITION") {
    Json lo = Json::array(), hi = Json::array();
    for (int c = 0; c < a.components; ++c) {
      double mn = 1e300, mx = -1e300;
      for (size_t v = 0; v < vertex_count; ++v) {
        mn = std::min(mn, a.values[v * a.components + c]);
        mx = std::max(mx, a.values[v * a.components + c]);
      }
      if (a.component_type == 5126) {
        lo.push_back(double(float(mn)));
        hi.push_back(double(float(mx)));
      } else {
        lo.push_back(int64_t(mn));
        hi.push_back(int64_t(mx));
      }
    }
    acc["min"] = lo;
    acc["max"] = hi;
  }
  return true;
}

Status read_base_mesh(const Document& doc, const Json& prim, BaseMesh* out) {
  const Json& attrs = member(prim, "attributes");
  if (!attrs.is_object() || !attrs.contains("POSITION")) return Status::Error("no POSITION attribute");
  const Json& exts = member(prim, "extensions");
  bool draco = exts.is_object() && exts.contains("KHR_draco_mesh_compression");
  *out = BaseMesh();
  if (draco) {
    const Json& ext = exts["KHR_draco_mesh_compression"];
    if (!ext.contains("bufferView") || !ext.contains("attributes"))
      return Status::Error("KHR_draco_mesh_compression lacks bufferView or attributes");
    const uint8_t* data;
    size_t size;
    Status st = buffer_view_bytes(doc, ext["bufferView"].get<int>(), &data, &size);
    if (!st.ok) return st;
    st = decode_draco(data, size, ext["attributes"], out);
    if (!st.ok) return st;
    // The accessors say how the decoded values are meant (e.g. normalized).
    for (VertexAttribute& a : out->attributes) {
      if (!attrs.contains(a.semantic)) continue;
      AccessorInfo info;
      if (accessor_info(doc, attrs[a.semantic].get<int>(), &info).ok) a.normalized = info.normalized;
    }
  } else {
    AccessorInfo pinfo;
    Status st = accessor_info(doc, attrs["POSITION"].get<int>(), &pinfo);
    if (!st.ok) return st;
    out->vertex_count = uint32_t(pinfo.count);
    st = primitive_triangles(doc, prim, out->vertex_count, &out->triangles);
    if (!st.ok) return st;
  }
  // Attributes not in the Draco buffer (or all of them) come from accessors.
  for (auto it = attrs.begin(); it != attrs.end(); ++it) {
    if (out->find(it.key())) continue;
    AccessorInfo info;
    Status st = accessor_info(doc, it->get<int>(), &info);
    if (!st.ok) return st;
    if (info.count != int64_t(out->vertex_count))
      return Status::Error(it.key() + " has " + std::to_string(info.count) + " values for " +
                           std::to_string(out->vertex_count) + " vertices");
    if (!info.has_data) return Status::Error(it.key() + " accessor has no data");
    VertexAttribute a;
    a.semantic = it.key();
    a.components = info.components;
    a.component_type = info.component_type;
    a.normalized = info.normalized;
    st = read_raw_values(doc, it->get<int>(), info.components, &a.values);
    if (!st.ok) return Status::Error(it.key() + ": " + st.message);
    out->attributes.push_back(std::move(a));
  }
  const VertexAttribute* position = out->find("POSITION");
  if (!position || position->components != 3)
    return Status::Error("POSITION has " + std::to_string(position ? position->components : 0) +
                         " components, not 3 (VEC3)");
  // POSITION first: Draco, and readers of this struct, expect it there.
  std::stable_partition(out->attributes.begin(), out->attributes.end(),
                        [](const VertexAttribute& a) { return a.semantic == "POSITION"; });
  return Status::Ok();
}

namespace {

// Float skin weights become normalised 8- or 16-bit integers, which Draco
// codes losslessly and compactly (as floats it would store them raw, 16
// bytes a vertex). Each vertex's weights that sum to 1 are rounded so that
// their integers sum to exactly 255 (65535), keeping them normalised as
// glTF requires; others are rounded one by one. A weight moves by at most
// one unit of the integer.
BaseMesh with_integer_weights(const BaseMesh& in, int bits) {
  BaseMesh out = in;
  if (bits <= 0) return out;
  const double top = bits <= 8 ? 255 : 65535;
  std::vector<VertexAttribute*> sets;
  for (VertexAttribute& a : out.attributes)
    if (a.semantic.rfind("WEIGHTS_", 0) == 0 && a.component_type == 5126) sets.push_back(&a);
  if (sets.empty()) return out;
  std::vector<std::pair<double, double*>> row;
  for (uint32_t v = 0; v < out.vertex_count; ++v) {
    row.clear();
    double sum = 0;
    for (VertexAttribute* a : sets)
      for (int c = 0; c < a->components; ++c) {
        double& w = a->values[size_t(v) * a->components + c];
        w = std::max(0.0, std::min(1.0, w));
        sum += w;
        row.emplace_back(0.0, &w);
      }
    const bool normalised = std::fabs(sum - 1.0) < 1e-3;
    double left = top;
    for (auto& [frac, w] : row) {
      double x = normalised ? *w / sum * top : *w * top;
      double whole = normalised ? std::floor(x) : std::nearbyint(x);
      frac = x - whole;
      *w = whole;
      left -= whole;
    }
    if (!normalised) continue;
    // Largest remainders first; ties to the earlier weight, deterministically.
    std::stable_sort(row.begin(), row.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
    for (size_t i = 0; left > 0.5 && i < row.size(); ++i, left -= 1) *row[i].second += 1;
  }
  // A weight that rounded to zero leaves its joint unused: the joint index
  // goes to 0 too, as glTF-Validator expects of unused joints.
  for (VertexAttribute* a : sets) {
    VertexAttribute* joints = nullptr;
    for (VertexAttribute& j : out.attributes)
      if (j.semantic == "JOINTS_" + a->semantic.substr(8) && j.components == a->components) joints = &j;
    const VertexAttribute* before = in.find(a->semantic);
    if (joints && before)
      for (size_t i = 0; i < a->values.size(); ++i)
        if (a->values[i] == 0 && before->values[i] != 0) joints->values[i] = 0;
    a->component_type = bits <= 8 ? 5121 : 5123;
    a->normalized = true;
  }
  return out;
}

// The checked input (|in|, weights as integers), its Draco mesh and bytes.
Status encode_checked(const BaseMesh& original, const DracoSettings& s, BaseMesh* in, BuiltMesh* mesh,
                      std::vector<uint8_t>* bytes) {
  // Draco quantises over bounding boxes in float32: NaN, infinity or a box
  // wider than float's range crashes it.
  for (const VertexAttribute& a : original.attributes)
    for (double v : a.values)
      if (!std::isfinite(v)) return Status::Error(a.semantic + " contains NaN or infinity");
  *in = with_integer_weights(original, s.weight_bits);
  if (!(position_range(*in) < 1e38)) return Status::Error("positions span more than Draco can quantise; use --base raw");
  build(*in, false, mesh);
  return encode_built(*mesh, *in, s, bytes);
}

}  // namespace

Status draco_size(const BaseMesh& original, const DracoSettings& s, size_t* bytes) {
  BaseMesh in;
  BuiltMesh mesh;
  std::vector<uint8_t> out;
  Status st = encode_checked(original, s, &in, &mesh, &out);
  *bytes = out.size();
  return st;
}

Status encode_draco(const BaseMesh& original, const DracoSettings& s, DracoResult* out) {
  BaseMesh in;
  BuiltMesh final_mesh;
  Status st = encode_checked(original, s, &in, &final_mesh, &out->bytes);
  if (!st.ok) return st;
  Json ids = Json::object();
  for (size_t i = 0; i < in.attributes.size(); ++i)
    ids[in.attributes[i].semantic] = final_mesh.mesh.attribute(final_mesh.att_ids[i])->unique_id();
  out->attribute_ids = ids;
  st = decode_draco(out->bytes.data(), out->bytes.size(), ids, &out->decoded);
  if (!st.ok) return st;
  const uint32_t Vd = out->decoded.vertex_count;
  const std::vector<double>& positions = out->decoded.find("POSITION")->values;

  // Draco does not say where each input vertex went. Encode a probe that
  // carries every vertex's index as an extra attribute; the extra attribute
  // can change Draco's traversal, so try probe speeds until the probe
  // decodes to exactly the final mesh's triangles and positions.
  BuiltMesh probe;
  build(in, true, &probe);
  for (int speed : {s.encode_speed, 7, 5, 10, 8, 6, 9, 0, 1, 2, 3, 4}) {
    DracoSettings ps = s;
    ps.encode_speed = speed;
    std::vector<uint8_t> probe_bytes;
    st = encode_built(probe, in, ps, &probe_bytes);
    if (!st.ok) return st;
    std::unique_ptr<draco::Mesh> pm;
    st = decode_mesh(probe_bytes.data(), probe_bytes.size(), &pm);
    if (!st.ok) return st;
    std::vector<uint32_t> probe_tris;
    read_faces(*pm, &probe_tris);
    if (pm->num_points() != Vd || probe_tris != out->decoded.triangles) continue;
    VertexAttribute pp;
    st = read_draco_attribute(pm->GetNamedAttribute(draco::GeometryAttribute::POSITION), Vd, &pp);
    if (!st.ok) return st;
    if (pp.values != positions) continue;
    const draco::PointAttribute* index = pm->attribute(pm->num_attributes() - 1);
    out->source.resize(Vd);
    for (uint32_t v = 0; v < Vd; ++v) {
      uint32_t src;
      index->GetValue(index->mapped_index(draco::PointIndex(v)), &src);
      if (src >= in.vertex_count) return Status::Error("Draco returned an unknown vertex");
      out->source[v] = src;
    }
    // The decoded attributes keep the input's meaning.
    for (VertexAttribute& a : out->decoded.attributes) {
      const VertexAttribute* orig = in.find(a.semantic);
      if (orig && stays_integer(*orig)) {
        a.component_type = orig->component_type;
        a.normalized = orig->normalized;
      } else {
        a.component_type = 5126;
        a.normalized = false;
      }
    }
    return Status::Ok();
  }
  return Status::Error("cannot map Draco's vertex order back to the input; use --base raw");
}

}  // namespace gltf
}  // namespace dmc
