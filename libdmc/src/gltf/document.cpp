#include "document.h"

#include "meshopt_input.h"

#include <sys/stat.h>
#include <tiny_gltf.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>

namespace dmc {
namespace gltf {

namespace {

bool ends_with(const std::string& s, const std::string& suffix) {
  if (s.size() < suffix.size()) return false;
  for (size_t i = 0; i < suffix.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(s[s.size() - suffix.size() + i])) != suffix[i])
      return false;
  return true;
}

Status read_file(const std::string& path, std::vector<uint8_t>* out) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return Status::Error("cannot open '" + path + "'");
  f.seekg(0, std::ios::end);
  std::streamoff n = f.tellg();
  if (n < 0) return Status::Error("cannot read '" + path + "'");
  f.seekg(0);
  out->resize(size_t(n));
  if (n > 0 && !f.read(reinterpret_cast<char*>(out->data()), n))
    return Status::Error("cannot read '" + path + "'");
  return Status::Ok();
}

uint32_t le32(const uint8_t* p) {
  return uint32_t(p[0]) | (uint32_t(p[1]) << 8) | (uint32_t(p[2]) << 16) | (uint32_t(p[3]) << 24);
}

// The JSON text of a GLB or .gltf file, with GLB container checks.
Status json_text(const std::vector<uint8_t>& file, bool* glb, std::string* text) {
  *glb = file.size() >= 4 && std::memcmp(file.data(), "glTF", 4) == 0;
  if (!*glb) {
    text->assign(file.begin(), file.end());
    return Status::Ok();
  }
  if (file.size() < 20) return Status::Error("truncated GLB header");
  uint64_t length = le32(&file[8]);
  if (le32(&file[4]) != 2) return Status::Error("GLB version is not 2");
  if (length > file.size()) return Status::Error("truncated GLB: header says " +
                                                 std::to_string(length) + " bytes, file has " +
                                                 std::to_string(file.size()));
  uint64_t chunk = le32(&file[12]);
  if (le32(&file[16]) != 0x4E4F534Au) return Status::Error("GLB first chunk is not JSON");
  if (20 + chunk > length) return Status::Error("truncated GLB JSON chunk");
  text->assign(file.begin() + 20, file.begin() + 20 + chunk);
  return Status::Ok();
}

// Deepest nesting of arrays and objects in JSON text (strings skipped):
// the JSON libraries copy and walk documents recursively, so a file nested
// thousands deep would exhaust the stack.
size_t json_depth(const std::string& t) {
  size_t depth = 0, deepest = 0;
  bool in_string = false;
  for (size_t i = 0; i < t.size(); ++i) {
    char c = t[i];
    if (in_string) {
      if (c == '\\') ++i;
      else if (c == '"') in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      deepest = std::max(deepest, ++depth);
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
  return deepest;
}
constexpr size_t kMaxJsonDepth = 256;

// tinygltf's message as one readable line: no newlines, data: URIs without
// their payload, and not longer than a line should be.
std::string one_line(std::string err) {
  while (!err.empty() && (err.back() == '\n' || err.back() == '\r')) err.pop_back();
  for (char& c : err)
    if (c == '\n' || c == '\r') c = ' ';
  for (size_t at = err.find("base64,"); at != std::string::npos; at = err.find("base64,", at + 7)) {
    size_t end = at + 7;
    while (end < err.size() && err[end] != ' ' && err[end] != '\'' && err[end] != '"') ++end;
    if (end - at > 7 + 16) err.replace(at + 7, end - at - 7, "...");
  }
  if (err.size() > 300) err = err.substr(0, 297) + "...";
  return err;
}

struct ImageSink {
  Document* doc;
};

// Keeps image bytes as they are: dmc never decodes or re-encodes textures.
bool keep_image_bytes(tinygltf::Image* image, const int index, std::string*, std::string*, int, int,
                      const unsigned char* bytes, int size, void* user) {
  auto* sink = static_cast<ImageSink*>(user);
  if (image->bufferView < 0 && bytes && size > 0) {
    sink->doc->uri_images[index].assign(bytes, bytes + size);
    sink->doc->uri_image_mime[index] = image->mimeType;
  }
  image->as_is = true;
  return true;
}

std::string mime_from_uri(const std::string& uri) {
  if (uri.rfind("data:", 0) == 0) {
    size_t semi = uri.find(';');
    if (semi != std::string::npos) return uri.substr(5, semi - 5);
  }
  if (ends_with(uri, ".png")) return "image/png";
  if (ends_with(uri, ".jpg") || ends_with(uri, ".jpeg")) return "image/jpeg";
  if (ends_with(uri, ".ktx2")) return "image/ktx2";
  if (ends_with(uri, ".webp")) return "image/webp";
  return "application/octet-stream";
}

// Visits every integer reference to a bufferView in the document.
void for_each_view_ref(Json& root, const std::function<void(Json&)>& f) {
  auto visit = [&](Json& obj, const char* key) {
    if (obj.is_object() && obj.contains(key) && obj[key].is_number_integer()) f(obj[key]);
  };
  if (root.contains("accessors") && root["accessors"].is_array())
    for (Json& a : root["accessors"]) {
      visit(a, "bufferView");
      if (a.is_object() && a.contains("sparse") && a["sparse"].is_object()) {
        Json& sp = a["sparse"];
        if (sp.contains("indices")) visit(sp["indices"], "bufferView");
        if (sp.contains("values")) visit(sp["values"], "bufferView");
      }
    }
  if (root.contains("images") && root["images"].is_array())
    for (Json& im : root["images"]) visit(im, "bufferView");
  // Extensions (KHR_draco_mesh_compression, ours, and others alike) name
  // their data by a "bufferView" key; ours also names the streams of target
  // NORMAL and TANGENT in its "attributes" (Draco's "attributes" are ids).
  std::function<void(Json&, bool)> walk = [&](Json& j, bool in_ext) {
    if (j.is_object()) {
      for (auto it = j.begin(); it != j.end(); ++it) {
        if (in_ext && it.key() == "bufferView" && it->is_number_integer()) f(*it);
        else walk(*it, in_ext || it.key() == "extensions");
        if (in_ext && it.key() == "DMC_mesh_morph_compression" && it->is_object()) {
          // Its "chunks" and "attributes" hold bufferView indices, alone or in arrays.
          auto refs = [&](Json& v) {
            if (v.is_number_integer()) f(v);
            else if (v.is_array())
              for (Json& e : v)
                if (e.is_number_integer()) f(e);
          };
          if (it->contains("chunks")) refs((*it)["chunks"]);
          if (it->contains("attributes") && (*it)["attributes"].is_object())
            for (Json& v : (*it)["attributes"]) refs(v);
        }
      }
    } else if (j.is_array()) {
      for (Json& e : j) walk(e, in_ext);
    }
  };
  walk(root, false);
}

std::string base64(const std::vector<uint8_t>& in) {
  static const char* tbl = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  for (size_t i = 0; i < in.size(); i += 3) {
    uint32_t n = uint32_t(in[i]) << 16;
    if (i + 1 < in.size()) n |= uint32_t(in[i + 1]) << 8;
    if (i + 2 < in.size()) n |= in[i + 2];
    out += tbl[(n >> 18) & 63];
    out += tbl[(n >> 12) & 63];
    out += i + 1 < in.size() ? tbl[(n >> 6) & 63] : '=';
    out += i + 2 < in.size() ? tbl[n & 63] : '=';
  }
  return out;
}

}  // namespace

const Json& member(const Json& obj, const char* key) {
  static const Json empty = Json::array();
  if (!obj.is_object()) return empty;
  auto it = obj.find(key);
  return it == obj.end() ? empty : *it;
}

// Visits every reference to an accessor (core glTF and the extensions above).
void for_each_accessor_ref(Json& root, const std::function<void(Json&)>& f) {
  auto visit_map = [&](Json& obj) {
    if (obj.is_object())
      for (auto it = obj.begin(); it != obj.end(); ++it)
        if (it->is_number_integer()) f(*it);
  };
  if (root.contains("meshes"))
    for (Json& mesh : root["meshes"])
      if (mesh.contains("primitives"))
        for (Json& prim : mesh["primitives"]) {
          if (prim.contains("attributes")) visit_map(prim["attributes"]);
          if (prim.contains("indices") && prim["indices"].is_number_integer()) f(prim["indices"]);
          if (prim.contains("targets"))
            for (Json& t : prim["targets"]) visit_map(t);
        }
  if (root.contains("animations"))
    for (Json& anim : root["animations"])
      if (anim.contains("samplers"))
        for (Json& s : anim["samplers"])
          for (const char* k : {"input", "output"})
            if (s.contains(k) && s[k].is_number_integer()) f(s[k]);
  if (root.contains("skins"))
    for (Json& skin : root["skins"])
      if (skin.contains("inverseBindMatrices") && skin["inverseBindMatrices"].is_number_integer())
        f(skin["inverseBindMatrices"]);
  if (root.contains("nodes"))
    for (Json& node : root["nodes"])
      if (node.contains("extensions") && node["extensions"].contains("EXT_mesh_gpu_instancing"))
        if (node["extensions"]["EXT_mesh_gpu_instancing"].contains("attributes"))
          visit_map(node["extensions"]["EXT_mesh_gpu_instancing"]["attributes"]);
}

// Removes accessors nothing references any more and renumbers the rest.
void drop_unreferenced_accessors(Json& root) {
  if (!root.contains("accessors")) return;
  size_t n = root["accessors"].size();
  std::vector<int64_t> remap(n, -1);
  for_each_accessor_ref(root, [&](Json& r) {
    int64_t i = r.get<int64_t>();
    if (i >= 0 && size_t(i) < n) remap[size_t(i)] = 0;
  });
  Json kept = Json::array();
  for (size_t i = 0; i < n; ++i)
    if (remap[i] == 0) {
      remap[i] = int64_t(kept.size());
      kept.push_back(root["accessors"][i]);
    }
  for_each_accessor_ref(root, [&](Json& r) {
    int64_t i = r.get<int64_t>();
    if (i >= 0 && size_t(i) < n) r = remap[size_t(i)];  // dangling ones stay dangling (i >= n > new count)
  });
  root["accessors"] = kept;
}

Status load_document(const std::string& path, Document* doc) {
  std::vector<uint8_t> file;
  Status st = read_file(path, &file);
  if (!st.ok) return st;
  size_t slash = path.find_last_of('/');
  std::string dir = slash == std::string::npos ? "." : path.substr(0, slash);
  st = parse_document(std::move(file), dir, doc);
  if (!st.ok) return Status::Error(path + ": " + st.message);
  return Status::Ok();
}

Status parse_document(std::vector<uint8_t> file, const std::string& dir, Document* doc) {
  *doc = Document();
  doc->file_bytes = file.size();
  std::string text;
  Status st = json_text(file, &doc->from_glb, &text);
  if (!st.ok) return st;
  doc->json_bytes = doc->from_glb ? text.size() : file.size();
  if (json_depth(text) > kMaxJsonDepth)
    return Status::Error("JSON nested more than " + std::to_string(kMaxJsonDepth) + " levels deep");
  st = expand_meshopt(&file);
  if (!st.ok) return st;
  st = json_text(file, &doc->from_glb, &text);
  if (!st.ok) return st;
  doc->json = Json::parse(text, nullptr, false);
  if (doc->json.is_discarded() || !doc->json.is_object()) return Status::Error("invalid JSON");

  // tinygltf 2.7 refuses primitives whose indices accessor has no
  // bufferView, as every KHR_draco_mesh_compression primitive has; dmc only
  // needs tinygltf to resolve buffers and images, so it gets the document
  // without those references.
  bool patched = false;
  Json for_loader = doc->json;
  if (for_loader.contains("meshes") && for_loader["meshes"].is_array())
    for (Json& mesh : for_loader["meshes"])
      if (mesh.is_object() && mesh.contains("primitives") && mesh["primitives"].is_array())
        for (Json& prim : mesh["primitives"]) {
          if (!prim.is_object() || !prim.contains("indices") || !prim["indices"].is_number_integer()) continue;
          size_t a = prim["indices"].get<size_t>();
          const Json& accs = member(doc->json, "accessors");
          if (a < accs.size() && accs[a].is_object() && !accs[a].contains("bufferView")) {
            prim.erase("indices");
            patched = true;
          }
        }
  if (patched) {
    std::string text2 = for_loader.dump();
    if (doc->from_glb) {
      while (text2.size() % 4) text2.push_back(' ');
      uint64_t json_chunk = le32(&file[12]);
      std::vector<uint8_t> glb(file.begin(), file.begin() + 12);
      auto put32 = [&](uint32_t v) { for (int i = 0; i < 4; ++i) glb.push_back(uint8_t(v >> (8 * i))); };
      put32(uint32_t(text2.size()));
      put32(0x4E4F534Au);
      glb.insert(glb.end(), text2.begin(), text2.end());
      glb.insert(glb.end(), file.begin() + long(20 + json_chunk), file.begin() + long(le32(&file[8])));
      uint32_t total = uint32_t(glb.size());
      for (int i = 0; i < 4; ++i) glb[8 + i] = uint8_t(total >> (8 * i));
      file.swap(glb);
    } else {
      text = text2;
    }
  }

  tinygltf::TinyGLTF loader;
  ImageSink sink{doc};
  loader.SetImageLoader(keep_image_bytes, &sink);
  tinygltf::Model model;
  std::string err, warn;
  bool ok = doc->from_glb
                ? loader.LoadBinaryFromMemory(&model, &err, &warn, file.data(),
                                              unsigned(file.size()), dir)
                : loader.LoadASCIIFromString(&model, &err, &warn, text.data(),
                                             unsigned(text.size()), dir);
  if (!ok) {
    err = one_line(err);
    return Status::Error(err.empty() ? "cannot parse glTF" : err);
  }
  // A .gltf's size is that of every file it is made of.
  auto external = [](const Json& obj) {
    const Json& uri = member(obj, "uri");
    return uri.is_string() && uri.get<std::string>().rfind("data:", 0) != 0;
  };
  const Json& buffers = member(doc->json, "buffers");
  for (size_t i = 0; i < model.buffers.size() && i < buffers.size(); ++i)
    if (external(buffers[i])) doc->file_bytes += model.buffers[i].data.size();
  const Json& images = member(doc->json, "images");
  for (const auto& kv : doc->uri_images)
    if (size_t(kv.first) < images.size() && external(images[size_t(kv.first)])) doc->file_bytes += kv.second.size();
  doc->buffers.clear();
  for (auto& b : model.buffers) doc->buffers.push_back(std::move(b.data));
  for (auto& kv : doc->uri_images)
    if (doc->uri_image_mime[kv.first].empty() && doc->json["images"][kv.first].contains("uri"))
      doc->uri_image_mime[kv.first] = mime_from_uri(doc->json["images"][kv.first]["uri"].get<std::string>());
  return Status::Ok();
}

Status buffer_view_bytes(const Document& doc, int index, const uint8_t** data, size_t* size) {
  const Json& views = member(doc.json, "bufferViews");
  if (index < 0 || size_t(index) >= views.size()) return Status::Error("bufferView index out of range");
  const Json& v = views[size_t(index)];
  if (!v.is_object() || !v.contains("buffer") || !v["buffer"].is_number_integer())
    return Status::Error("bufferView " + std::to_string(index) + " has no buffer");
  int64_t b = v["buffer"].get<int64_t>();
  int64_t off = v.value("byteOffset", int64_t(0));
  int64_t len = v.value("byteLength", int64_t(-1));
  if (b < 0 || size_t(b) >= doc.buffers.size())
    return Status::Error("bufferView " + std::to_string(index) + " names a missing buffer");
  const std::vector<uint8_t>& buf = doc.buffers[size_t(b)];
  if (off < 0 || len < 0 || uint64_t(off) + uint64_t(len) > buf.size())
    return Status::Error("bufferView " + std::to_string(index) + " lies outside its buffer");
  *data = buf.data() + off;
  *size = size_t(len);
  return Status::Ok();
}

int add_buffer_view(Document* doc, const std::vector<uint8_t>& bytes) {
  Json& root = doc->json;
  if (!root.contains("buffers")) root["buffers"] = Json::array();
  if (!root.contains("bufferViews")) root["bufferViews"] = Json::array();
  int buffer = int(doc->buffers.size());
  doc->buffers.push_back(bytes);
  root["buffers"].push_back({{"byteLength", bytes.size()}});
  root["bufferViews"].push_back({{"buffer", buffer}, {"byteLength", bytes.size()}});
  return int(root["bufferViews"].size()) - 1;
}

void declare_extension(Json* root, const std::string& name, bool required) {
  auto add = [&](const char* key) {
    Json& list = (*root)[key];
    if (!list.is_array()) list = Json::array();
    for (const Json& e : list)
      if (e == name) return;
    list.push_back(name);
  };
  add("extensionsUsed");
  if (required) add("extensionsRequired");
}

void drop_extension_if_unused(Json* root, const std::string& name) {
  bool used = false;
  std::function<void(const Json&)> walk = [&](const Json& j) {
    if (used) return;
    if (j.is_object()) {
      auto ext = j.find("extensions");
      if (ext != j.end() && ext->is_object() && ext->contains(name)) used = true;
      for (const Json& v : j) walk(v);
    } else if (j.is_array()) {
      for (const Json& v : j) walk(v);
    }
  };
  walk(*root);
  if (used) return;
  for (const char* key : {"extensionsUsed", "extensionsRequired"}) {
    if (!root->contains(key)) continue;
    Json kept = Json::array();
    for (const Json& e : (*root)[key])
      if (e != name) kept.push_back(e);
    if (kept.empty()) root->erase(key);
    else (*root)[key] = kept;
  }
}

namespace {

size_t append_aligned(std::vector<uint8_t>* bin, const uint8_t* data, size_t size) {
  while (bin->size() % 4) bin->push_back(0);
  size_t offset = bin->size();
  bin->insert(bin->end(), data, data + size);
  return offset;
}

// The byte ranges of a view its accessors use, for a view that only
// accessors refer to: a view shared by several primitives (one index buffer
// for a whole avatar) keeps only what is still referenced once some of them
// have moved into Draco. Empty when the view must be copied whole.
struct ViewUse {
  bool whole = false;
  std::vector<size_t> accessors;
};

std::vector<ViewUse> view_uses(Json& root, size_t nviews) {
  std::vector<ViewUse> uses(nviews);
  std::vector<size_t> refs(nviews, 0);
  for_each_view_ref(root, [&](Json& ref) {
    int64_t v = ref.get<int64_t>();
    if (v >= 0 && size_t(v) < nviews) ++refs[size_t(v)];
  });
  const Json& accessors = member(root, "accessors");
  for (size_t i = 0; i < accessors.size(); ++i) {
    const Json& a = accessors[i];
    if (!a.is_object() || !a.contains("bufferView") || !a["bufferView"].is_number_integer()) continue;
    int64_t v = a["bufferView"].get<int64_t>();
    if (v >= 0 && size_t(v) < nviews) uses[size_t(v)].accessors.push_back(i);
  }
  for (size_t v = 0; v < nviews; ++v) uses[v].whole = uses[v].accessors.size() != refs[v];
  return uses;
}

// [begin, end) of accessor |a| in its view, or false if not a plain
// vector or scalar accessor that fits.
bool accessor_range(const Json& a, const Json& view, size_t view_size, size_t* begin, size_t* end) {
  static const std::map<std::string, int> comps = {{"SCALAR", 1}, {"VEC2", 2}, {"VEC3", 3}, {"VEC4", 4}};
  int ct = a.value("componentType", 0);
  int size = ct == 5120 || ct == 5121 ? 1 : ct == 5122 || ct == 5123 ? 2 : ct == 5125 || ct == 5126 ? 4 : 0;
  auto it = comps.find(a.value("type", ""));
  int64_t count = a.value("count", int64_t(-1)), offset = a.value("byteOffset", int64_t(0));
  if (!size || it == comps.end() || count < 0 || offset < 0) return false;
  const int64_t elem = int64_t(size) * it->second, stride = view.value("byteStride", elem);
  if (stride < elem || count > int64_t(1) << 40) return false;
  const int64_t length = count ? stride * (count - 1) + elem : 0;
  if (uint64_t(offset) + uint64_t(length) > view_size) return false;
  *begin = size_t(offset);
  *end = size_t(offset + length);
  return true;
}

using Parts = std::vector<std::pair<size_t, size_t>>;

// The parts [begin, end) of a view its accessors use, on a grid of |unit|
// bytes (4, so that each accessor keeps its alignment, or a meshopt view's
// stride, so that whole vertices stay together); empty if the view is
// better kept whole.
Parts used_parts(size_t size, const Json& view, const ViewUse& use, const Json& accessors, size_t unit) {
  if (use.whole || use.accessors.empty()) return {};
  Parts parts, ranges;
  for (size_t i : use.accessors) {
    size_t b, e;
    if (!accessor_range(accessors[i], view, size, &b, &e)) return {};
    ranges.emplace_back(b / unit * unit, std::min(size, (e + unit - 1) / unit * unit));
  }
  std::sort(ranges.begin(), ranges.end());
  for (const auto& r : ranges)
    if (!parts.empty() && r.first <= parts.back().second) parts.back().second = std::max(parts.back().second, r.second);
    else parts.push_back(r);
  size_t used = 0;
  for (const auto& p : parts) used += p.second - p.first;
  if (used + 64 >= size) return {};
  return parts;
}

// The parts' bytes, one after the other, and the accessors' byteOffsets
// moved to match.
std::vector<uint8_t> gather_parts(const uint8_t* data, const Parts& parts, const ViewUse& use, Json& accessors) {
  std::vector<uint8_t> out;
  std::vector<size_t> moved;
  for (const auto& p : parts) {
    moved.push_back(out.size());
    out.insert(out.end(), data + p.first, data + p.second);
  }
  for (size_t i : use.accessors) {
    Json& a = accessors[i];
    size_t off = size_t(a.value("byteOffset", int64_t(0)));
    size_t k = size_t(std::upper_bound(parts.begin(), parts.end(), std::make_pair(off, SIZE_MAX)) - parts.begin()) - 1;
    a["byteOffset"] = moved[k] + (off - parts[k].first);
  }
  return out;
}

// A meshopt view of which only parts are still used: those parts, coded
// again (without the filter, whose input the decoded bytes no longer are).
// False if the view is kept whole.
bool trim_meshopt_view(const uint8_t* data, size_t size, Json& view, const ViewUse& use, Json& accessors,
                       std::vector<uint8_t>* decoded, std::vector<uint8_t>* packed) {
  Json& ext = view["extensions"][view[kMeshoptDecoded].get<std::string>()];
  const std::string mode = ext.value("mode", "");
  const size_t stride = size_t(ext.value("byteStride", int64_t(0)));
  if (stride == 0 || size % stride != 0) return false;
  Parts parts = used_parts(size, view, use, accessors, mode == "ATTRIBUTES" ? stride : 4);
  if (parts.empty()) return false;
  std::vector<uint8_t> trimmed = gather_parts(data, parts, use, accessors);
  const std::string new_mode = mode == "ATTRIBUTES" ? mode : "INDICES";
  if (!encode_meshopt(trimmed.data(), trimmed.size() / stride, stride, new_mode, packed).ok) return false;
  ext["mode"] = new_mode;
  ext["count"] = trimmed.size() / stride;
  ext["byteLength"] = packed->size();
  ext.erase("filter");
  view["byteLength"] = trimmed.size();
  *decoded = std::move(trimmed);
  return true;
}

// The compressed bytes a meshopt view's extension points at, bounds-checked.
Status meshopt_source(const Document& doc, const Json& view, const uint8_t** data, size_t* size) {
  const Json& ext = member(member(view, "extensions"), view[kMeshoptDecoded].get<std::string>().c_str());
  int64_t b = ext.value("buffer", int64_t(-1)), off = ext.value("byteOffset", int64_t(0));
  int64_t len = ext.value("byteLength", int64_t(-1));
  if (b < 0 || size_t(b) >= doc.buffers.size() || off < 0 || len < 0 ||
      uint64_t(off) + uint64_t(len) > doc.buffers[size_t(b)].size())
    return Status::Error("meshopt bufferView lies outside its buffer");
  *data = doc.buffers[size_t(b)].data() + off;
  *size = size_t(len);
  return Status::Ok();
}

// The bytes of every referenced bufferView, packed into one buffer, and the
// views renumbered in |root|. Views that arrived meshopt-compressed carry
// their compressed bytes along; |for_file| writes only those, with the view
// itself in a fallback buffer (|fallback_bytes| long) as the extension
// prescribes, where the in-memory layout keeps both.
Status pack_views(const Document& doc, Json* root_io, std::vector<uint8_t>* bin_out, Json* views_out, bool for_file,
                  uint64_t* fallback_bytes) {
  Json& root = *root_io;
  std::vector<uint8_t>& bin = *bin_out;
  Json& views = *views_out;
  const size_t nviews = root.contains("bufferViews") ? root["bufferViews"].size() : 0;
  std::set<int64_t> used;
  for_each_view_ref(root, [&](Json& ref) { used.insert(ref.get<int64_t>()); });
  for (int64_t u : used)
    if (u < 0 || size_t(u) >= nviews) return Status::Error("bufferView reference out of range");
  views = Json::array();
  std::vector<int64_t> remap(nviews, -1);
  auto append = [&](const uint8_t* data, size_t size) { return append_aligned(&bin, data, size); };
  const std::vector<ViewUse> uses = view_uses(root, nviews);
  *fallback_bytes = 0;
  for (size_t i = 0; i < nviews; ++i) {
    if (!used.count(int64_t(i))) continue;
    const uint8_t* data;
    size_t size;
    Status st = buffer_view_bytes(doc, int(i), &data, &size);
    if (!st.ok) return st;
    Json v = root["bufferViews"][i];
    v["buffer"] = 0;
    if (is_meshopt_view(v)) {
      const uint8_t* packed = nullptr;
      size_t packed_size = 0;
      st = meshopt_source(doc, v, &packed, &packed_size);
      if (!st.ok) return st;
      std::vector<uint8_t> trimmed, repacked;
      if (for_file && root.contains("accessors") &&
          trim_meshopt_view(data, size, v, uses[i], root["accessors"], &trimmed, &repacked)) {
        packed = repacked.data();
        packed_size = repacked.size();
        size = trimmed.size();
      }
      const std::string name = v[kMeshoptDecoded].get<std::string>();
      Json& ext = v["extensions"][name];
      ext["buffer"] = 0;
      ext["byteOffset"] = append(packed, packed_size);
      if (for_file) {
        v.erase(kMeshoptDecoded);
        v["buffer"] = 1;
        *fallback_bytes = (*fallback_bytes + 3) / 4 * 4;
        v["byteOffset"] = *fallback_bytes;
        *fallback_bytes += size;
        remap[i] = int64_t(views.size());
        views.push_back(v);
        continue;
      }
    }
    // A meshopt view's data must stay whole: its compressed bytes decode to all of it.
    Parts parts;
    if (!is_meshopt_view(v) && root.contains("accessors"))
      parts = used_parts(size, v, uses[i], root["accessors"], 4);
    if (!parts.empty()) {
      std::vector<uint8_t> kept = gather_parts(data, parts, uses[i], root["accessors"]);
      v["byteOffset"] = append(kept.data(), kept.size());
      v["byteLength"] = kept.size();
    } else {
      v["byteOffset"] = append(data, size);
    }
    remap[i] = int64_t(views.size());
    views.push_back(v);
  }
  for_each_view_ref(root, [&](Json& ref) { ref = remap[size_t(ref.get<int64_t>())]; });
  return Status::Ok();
}

}  // namespace

// In place, so that references into the document stay valid.
Status compact_buffers(Document* doc) {
  Json& root = doc->json;
  std::vector<uint8_t> bin;
  Json views;
  uint64_t fallback = 0;
  Status st = pack_views(*doc, &root, &bin, &views, false, &fallback);
  if (!st.ok) return st;
  if (views.empty()) {
    root.erase("bufferViews");
    root.erase("buffers");
    doc->buffers.clear();
  } else {
    root["bufferViews"] = views;
    root["buffers"] = Json::array({Json{{"byteLength", bin.size()}}});
    doc->buffers.clear();
    doc->buffers.push_back(std::move(bin));
  }
  return Status::Ok();
}

// The double with the fewest significant digits that is the same float32
// as |d| (glTF's numbers are float32 to every loader; a double written with
// more digits than float32 has, as some exporters do, is rounded to it).
double shortest_float(double d) {
  const float f = float(d);
  if (!std::isnormal(f)) return d;
  char text[32];
  for (int digits = 1; digits <= 9; ++digits) {
    std::snprintf(text, sizeof text, "%.*g", digits, d);
    if (std::strtof(text, nullptr) == f) return std::strtod(text, nullptr);
  }
  return d;
}

Status serialise_document(const Document& doc, bool glb, std::vector<uint8_t>* out) {
  Json root = doc.json;
  std::vector<uint8_t> bin;
  Json views;
  uint64_t fallback = 0;
  Status st = pack_views(doc, &root, &bin, &views, true, &fallback);
  if (!st.ok) return st;
  auto append = [&](const uint8_t* data, size_t size) { return append_aligned(&bin, data, size); };
  for (const auto& kv : doc.uri_images) {
    Json& im = root["images"][size_t(kv.first)];
    size_t offset = append(kv.second.data(), kv.second.size());
    views.push_back({{"buffer", 0}, {"byteOffset", offset}, {"byteLength", kv.second.size()}});
    im.erase("uri");
    im["bufferView"] = views.size() - 1;
    im["mimeType"] = doc.uri_image_mime.count(kv.first) ? doc.uri_image_mime.at(kv.first)
                                                        : std::string("application/octet-stream");
  }
  while (bin.size() % 4) bin.push_back(0);
  if (views.empty()) {
    root.erase("bufferViews");
    root.erase("buffers");
  } else {
    root["bufferViews"] = views;
    Json buffer = {{"byteLength", bin.size()}};
    if (!glb) buffer["uri"] = "data:application/octet-stream;base64," + base64(bin);
    root["buffers"] = Json::array({buffer});
  }
  // Views written meshopt-compressed need the extension, and their
  // fallback buffer, which holds no bytes.
  for (const char* name : {kMeshopt, "KHR_meshopt_compression"}) {
    bool written = false;
    for (const Json& v : views) written = written || member(v, "extensions").contains(name);
    if (written) {
      root["buffers"].push_back({{"byteLength", fallback}, {"extensions", {{name, {{"fallback", true}}}}}});
      declare_extension(&root, name, true);
    } else {
      drop_extension_if_unused(&root, name);
    }
  }
  // Integral numbers as integers ("0" rather than "0.0"), and others with
  // the shortest digits that give the same float32 ("2.2" rather than
  // "2.200000047683716"): the same numbers to a glTF reader, which reads
  // them as float32, in fewer bytes.
  // Only accessors, nodes, meshes and animations, whose numbers glTF
  // defines as float32 data or transforms, are rewritten so; materials,
  // extensions and application data ("extras") keep their numbers as written.
  std::function<void(Json&, bool)> integral = [&](Json& j, bool user) {
    if (j.is_number_float()) {
      double d = j.get<double>();
      if (std::isfinite(d) && d == std::floor(d) && std::fabs(d) < 9007199254740992.0 && !(d == 0 && std::signbit(d)))
        j = int64_t(d);
      else if (std::isfinite(d) && !user) j = shortest_float(d);
    } else if (j.is_object()) {
      for (auto it = j.begin(); it != j.end(); ++it)
        integral(*it, user || it.key() == "extras" || it.key() == "extensions");
    } else if (j.is_array()) {
      for (Json& e : j) integral(e, user);
    }
  };
  for (auto it = root.begin(); it != root.end(); ++it) {
    const std::string& k = it.key();
    integral(*it, !(k == "accessors" || k == "nodes" || k == "meshes" || k == "animations"));
  }
  std::string text = root.dump();
  out->clear();
  if (!glb) {
    out->assign(text.begin(), text.end());
    return Status::Ok();
  }
  while (text.size() % 4) text.push_back(' ');
  uint64_t total = 12 + 8 + text.size() + (bin.empty() ? 0 : 8 + bin.size());
  if (total > 0xFFFFFFFFull) return Status::Error("output larger than the 4 GB a GLB can hold");
  auto u32 = [&](uint32_t v) {
    for (int i = 0; i < 4; ++i) out->push_back(uint8_t(v >> (8 * i)));
  };
  out->insert(out->end(), {'g', 'l', 'T', 'F'});
  u32(2);
  u32(uint32_t(total));
  u32(uint32_t(text.size()));
  u32(0x4E4F534Au);
  out->insert(out->end(), text.begin(), text.end());
  if (!bin.empty()) {
    u32(uint32_t(bin.size()));
    u32(0x004E4942u);
    out->insert(out->end(), bin.begin(), bin.end());
  }
  return Status::Ok();
}

Status write_file_atomic(const std::string& path, const std::vector<uint8_t>& bytes) {
  std::string tmpl = path + ".tmp.XXXXXX";
  std::vector<char> name(tmpl.begin(), tmpl.end());
  name.push_back('\0');
  int fd = mkstemp(name.data());
  if (fd < 0) return Status::Error("cannot create a file next to '" + path + "'");
  // mkstemp makes the file private; give it the permissions a plain create would.
  static const mode_t mask = [] {
    mode_t m = umask(0);
    umask(m);
    return m;
  }();
  fchmod(fd, 0666 & ~mask);
  size_t done = 0;
  while (done < bytes.size()) {
    ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n <= 0) {
      ::close(fd);
      ::unlink(name.data());
      return Status::Error("cannot write '" + path + "'");
    }
    done += size_t(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    ::unlink(name.data());
    return Status::Error("cannot write '" + path + "'");
  }
  if (std::rename(name.data(), path.c_str()) != 0) {
    ::unlink(name.data());
    return Status::Error("cannot create '" + path + "'");
  }
  return Status::Ok();
}

Status save_document(const Document& doc, const std::string& path) {
  std::vector<uint8_t> bytes;
  Status st = serialise_document(doc, !ends_with(path, ".gltf"), &bytes);
  if (!st.ok) return st;
  return write_file_atomic(path, bytes);
}

}  // namespace gltf
}  // namespace dmc
