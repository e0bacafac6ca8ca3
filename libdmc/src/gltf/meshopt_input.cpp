#include "meshopt_input.h"

#include <meshoptimizer.h>

#include <algorithm>
#include <cstring>

namespace dmc {
namespace gltf {

namespace {

uint32_t le32(const uint8_t* p) {
  return uint32_t(p[0]) | (uint32_t(p[1]) << 8) | (uint32_t(p[2]) << 16) | (uint32_t(p[3]) << 24);
}

bool uses_meshopt(const Json& j, std::string* name) {
  for (const Json& e : member(j, "extensionsUsed"))
    if (e == "EXT_meshopt_compression" || e == "KHR_meshopt_compression") {
      *name = e.get<std::string>();
      return true;
    }
  return false;
}

Status decode_view(const Json& ext, const std::vector<uint8_t>& bin, std::vector<uint8_t>* out) {
  int64_t buffer = ext.value("buffer", -1), offset = ext.value("byteOffset", int64_t(0));
  int64_t length = ext.value("byteLength", int64_t(-1)), stride = ext.value("byteStride", int64_t(0));
  int64_t count = ext.value("count", int64_t(-1));
  std::string mode = ext.value("mode", ""), filter = ext.value("filter", "NONE");
  if (buffer != 0) return Status::Error("meshopt data outside the GLB binary chunk is not supported");
  if (offset < 0 || length < 0 || uint64_t(offset) + uint64_t(length) > bin.size())
    return Status::Error("meshopt bufferView lies outside its buffer");
  if (count < 0 || stride <= 0 || stride > 256 || count > (int64_t(1) << 28))
    return Status::Error("meshopt bufferView has a bad count or stride");
  // What EXT_meshopt_compression requires of each mode and filter, and what
  // the meshoptimizer decoders assert.
  const bool index_mode = mode == "TRIANGLES" || mode == "INDICES";
  if (mode == "ATTRIBUTES" && stride % 4 != 0)
    return Status::Error("meshopt ATTRIBUTES byteStride " + std::to_string(stride) + " is not a multiple of 4");
  if (index_mode && stride != 2 && stride != 4)
    return Status::Error("meshopt " + mode + " byteStride " + std::to_string(stride) + " is not 2 or 4");
  if (mode == "TRIANGLES" && count % 3 != 0) return Status::Error("meshopt TRIANGLES count is not a multiple of 3");
  if (filter != "NONE" && mode != "ATTRIBUTES") return Status::Error("meshopt filter on a " + mode + " bufferView");
  if ((filter == "OCTAHEDRAL" && stride != 4 && stride != 8) || (filter == "QUATERNION" && stride != 8))
    return Status::Error("meshopt " + filter + " filter with byteStride " + std::to_string(stride));
  out->assign(size_t(count * stride), 0);
  const unsigned char* src = bin.data() + offset;
  int rc = -1;
  if (mode == "ATTRIBUTES") rc = meshopt_decodeVertexBuffer(out->data(), size_t(count), size_t(stride), src, size_t(length));
  else if (mode == "TRIANGLES") rc = meshopt_decodeIndexBuffer(out->data(), size_t(count), size_t(stride), src, size_t(length));
  else if (mode == "INDICES") rc = meshopt_decodeIndexSequence(out->data(), size_t(count), size_t(stride), src, size_t(length));
  else return Status::Error("unknown meshopt mode '" + mode + "'");
  if (rc != 0) return Status::Error("meshopt decoding failed (" + std::to_string(rc) + ")");
  if (filter == "OCTAHEDRAL") meshopt_decodeFilterOct(out->data(), size_t(count), size_t(stride));
  else if (filter == "QUATERNION") meshopt_decodeFilterQuat(out->data(), size_t(count), size_t(stride));
  else if (filter == "EXPONENTIAL") meshopt_decodeFilterExp(out->data(), size_t(count), size_t(stride));
  else if (filter != "NONE") return Status::Error("unknown meshopt filter '" + filter + "'");
  return Status::Ok();
}

}  // namespace

bool is_meshopt_view(const Json& view) { return view.is_object() && view.contains(kMeshoptDecoded); }

Status expand_meshopt(std::vector<uint8_t>* file) {
  std::vector<uint8_t>& f = *file;
  if (f.size() < 20 || std::memcmp(f.data(), "glTF", 4) != 0) return Status::Ok();
  uint64_t json_len = le32(&f[12]);
  if (20 + json_len > f.size()) return Status::Ok();  // the loader reports it
  Json j = Json::parse(f.begin() + 20, f.begin() + long(20 + json_len), nullptr, false);
  std::string name;
  if (j.is_discarded() || !j.is_object() || !uses_meshopt(j, &name)) return Status::Ok();
  std::vector<uint8_t> bin;
  uint64_t pos = 20 + json_len;
  if (pos + 8 <= f.size() && le32(&f[pos + 4]) == 0x004E4942u) {
    uint64_t len = le32(&f[pos]);
    if (pos + 8 + len > f.size()) return Status::Error("truncated GLB binary chunk");
    bin.assign(f.begin() + long(pos + 8), f.begin() + long(pos + 8 + len));
  }
  // Decoded views go after the original binary chunk, in buffer 0.
  Json& views = j["bufferViews"];
  for (Json& v : views) {
    if (!v.is_object() || !v.contains("extensions") || !v["extensions"].contains(name)) continue;
    std::vector<uint8_t> data;
    Status st = decode_view(v["extensions"][name], bin, &data);
    if (!st.ok) return st;
    while (bin.size() % 4) bin.push_back(0);
    v["buffer"] = 0;
    v["byteOffset"] = bin.size();
    v["byteLength"] = data.size();
    bin.insert(bin.end(), data.begin(), data.end());
    v[kMeshoptDecoded] = name;
  }
  // Fallback buffers hold no data; drop them and renumber the others.
  Json& buffers = j["buffers"];
  std::vector<int64_t> remap(buffers.size(), -1);
  Json kept = Json::array();
  for (size_t i = 0; i < buffers.size(); ++i) {
    bool fallback = buffers[i].contains("extensions") && buffers[i]["extensions"].contains(name);
    if (fallback) continue;
    remap[i] = int64_t(kept.size());
    kept.push_back(buffers[i]);
  }
  for (Json& v : views)
    if (v.contains("buffer") && v["buffer"].is_number_integer()) {
      int64_t b = v["buffer"].get<int64_t>();
      if (b < 0 || size_t(b) >= remap.size() || remap[size_t(b)] < 0)
        return Status::Error("bufferView refers to a meshopt fallback buffer without compressed data");
      v["buffer"] = remap[size_t(b)];
    }
  while (bin.size() % 4) bin.push_back(0);
  if (kept.empty()) kept.push_back(Json::object());
  kept[0]["byteLength"] = bin.size();
  j["buffers"] = kept;
  for (const char* key : {"extensionsUsed", "extensionsRequired"}) {
    if (!j.contains(key)) continue;
    Json list = Json::array();
    for (const Json& e : j[key])
      if (e != name) list.push_back(e);
    j[key] = list;
  }
  std::string text = j.dump();
  while (text.size() % 4) text.push_back(' ');
  std::vector<uint8_t> out(f.begin(), f.begin() + 12);
  auto put = [&](uint32_t v) { for (int i = 0; i < 4; ++i) out.push_back(uint8_t(v >> (8 * i))); };
  put(uint32_t(text.size()));
  put(0x4E4F534Au);
  out.insert(out.end(), text.begin(), text.end());
  put(uint32_t(bin.size()));
  put(0x004E4942u);
  out.insert(out.end(), bin.begin(), bin.end());
  uint32_t total = uint32_t(out.size());
  for (int i = 0; i < 4; ++i) out[8 + i] = uint8_t(total >> (8 * i));
  f.swap(out);
  return Status::Ok();
}

Status encode_meshopt(const uint8_t* data, size_t count, size_t stride, const std::string& mode,
                      std::vector<uint8_t>* out) {
  if (mode == "ATTRIBUTES") {
    if (stride == 0 || stride % 4 != 0 || stride > 256) return Status::Error("meshopt attributes need a stride of 4..256");
    static const bool v0 = [] {
      meshopt_encodeVertexVersion(0);
      return true;
    }();
    (void)v0;
    out->resize(meshopt_encodeVertexBufferBound(count, stride));
    out->resize(meshopt_encodeVertexBuffer(out->data(), out->size(), data, count, stride));
  } else if (mode == "INDICES" && (stride == 2 || stride == 4)) {
    std::vector<uint32_t> idx(count);
    for (size_t i = 0; i < count; ++i) {
      uint32_t v = 0;
      std::memcpy(&v, data + i * stride, stride);
      idx[i] = v;
    }
    meshopt_encodeIndexVersion(1);
    out->resize(meshopt_encodeIndexSequenceBound(count, count ? *std::max_element(idx.begin(), idx.end()) + 1 : 0));
    out->resize(meshopt_encodeIndexSequence(out->data(), out->size(), idx.data(), count));
  } else {
    return Status::Error("cannot code meshopt mode " + mode);
  }
  if (out->empty()) return Status::Error("meshopt encoding failed");
  return Status::Ok();
}

}  // namespace gltf
}  // namespace dmc
