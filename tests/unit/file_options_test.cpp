// The converter's file-level options on files built for the purpose: target
// normals (compress, keep, recompute), --fallback, --draco-all, .gltf with
// an external buffer, and real-world files whose textures must pass through.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "gltf/accessor.h"
#include "gltf/compare.h"
#include "gltf/document.h"
#include "gltf/encode_file.h"
#include "gltf/morph_file.h"
#include "test_files.h"
#include "test_meshes.h"

namespace dmc {
namespace {

namespace fs = std::filesystem;
using gltf::Json;

using test::TempDir;

std::vector<uint8_t> bytes_of(const std::vector<float>& f) {
  std::vector<uint8_t> b(f.size() * 4);
  std::memcpy(b.data(), f.data(), b.size());
  return b;
}

// Area-weighted vertex normals of one frame.
std::vector<float> normals(const std::vector<float>& p, const std::vector<uint32_t>& tris) {
  std::vector<float> n(p.size(), 0.0f);
  for (size_t t = 0; t + 2 < tris.size(); t += 3) {
    const float *a = &p[3 * tris[t]], *b = &p[3 * tris[t + 1]], *c = &p[3 * tris[t + 2]];
    float u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    float x[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
    for (int k = 0; k < 3; ++k)
      for (int i = 0; i < 3; ++i) n[3 * tris[t + k] + i] += x[i];
  }
  for (size_t v = 0; v < n.size(); v += 3) {
    float l = std::sqrt(n[v] * n[v] + n[v + 1] * n[v + 1] + n[v + 2] * n[v + 2]);
    for (int i = 0; i < 3; ++i) n[v + i] = l > 0 ? n[v + i] / l : (i == 1 ? 1.0f : 0.0f);
  }
  return n;
}

// A wave grid with POSITION and NORMAL targets, written as GLB (or .gltf
// with an external .bin when |external| is set).
struct NormalFile {
  MorphPrimitive m;
  std::vector<float> base_normals, normal_targets;
};

NormalFile make_normal_file(const std::string& path, bool external = false) {
  NormalFile nf;
  nf.m = test::wave_grid(16, 24);
  const uint32_t V = nf.m.vertex_count, T = nf.m.target_count();
  nf.base_normals = normals(nf.m.base, nf.m.indices);
  for (uint32_t t = 0; t < T; ++t) {
    std::vector<float> p = nf.m.base;
    for (size_t i = 0; i < p.size(); ++i) p[i] += nf.m.targets[size_t(t) * V * 3 + i];
    std::vector<float> n = normals(p, nf.m.indices);
    for (size_t i = 0; i < n.size(); ++i) nf.normal_targets.push_back(n[i] - nf.base_normals[i]);
  }
  std::vector<uint8_t> bin;
  Json views = Json::array(), accessors = Json::array();
  auto add = [&](const std::vector<uint8_t>& b, const char* type, int component, size_t count, bool bounds,
                 const float* f) {
    while (bin.size() % 4) bin.push_back(0);
    views.push_back({{"buffer", 0}, {"byteOffset", bin.size()}, {"byteLength", b.size()}});
    bin.insert(bin.end(), b.begin(), b.end());
    Json a = {{"bufferView", views.size() - 1}, {"componentType", component}, {"count", count}, {"type", type}};
    if (bounds) {
      float lo[3] = {1e30f, 1e30f, 1e30f}, hi[3] = {-1e30f, -1e30f, -1e30f};
      for (size_t v = 0; v < count; ++v)
        for (int i = 0; i < 3; ++i) lo[i] = std::min(lo[i], f[3 * v + i]), hi[i] = std::max(hi[i], f[3 * v + i]);
      a["min"] = {lo[0], lo[1], lo[2]};
      a["max"] = {hi[0], hi[1], hi[2]};
    }
    accessors.push_back(a);
    return int(accessors.size()) - 1;
  };
  int pos = add(bytes_of(nf.m.base), "VEC3", 5126, V, true, nf.m.base.data());
  int nor = add(bytes_of(nf.base_normals), "VEC3", 5126, V, false, nullptr);
  std::vector<uint8_t> ib(nf.m.indices.size() * 4);
  std::memcpy(ib.data(), nf.m.indices.data(), ib.size());
  int idx = add(ib, "SCALAR", 5125, nf.m.indices.size(), false, nullptr);
  Json targets = Json::array();
  for (uint32_t t = 0; t < T; ++t) {
    std::vector<float> pt(nf.m.targets.begin() + long(size_t(t) * V * 3), nf.m.targets.begin() + long(size_t(t + 1) * V * 3));
    std::vector<float> nt(nf.normal_targets.begin() + long(size_t(t) * V * 3),
                          nf.normal_targets.begin() + long(size_t(t + 1) * V * 3));
    int a = add(bytes_of(pt), "VEC3", 5126, V, true, pt.data());
    int b = add(bytes_of(nt), "VEC3", 5126, V, false, nullptr);
    targets.push_back({{"POSITION", a}, {"NORMAL", b}});
  }
  Json doc = {{"asset", {{"version", "2.0"}}},
              {"scene", 0},
              {"scenes", {{{"nodes", {0}}}}},
              {"nodes", {{{"mesh", 0}, {"name", "grid"}, {"extras", {{"kept", true}}}}}},
              {"meshes",
               {{{"primitives", {{{"attributes", {{"POSITION", pos}, {"NORMAL", nor}}}, {"indices", idx},
                                  {"targets", targets}}}},
                 {"weights", std::vector<double>(T, 0.0)}}}},
              {"accessors", accessors},
              {"bufferViews", views}};
  while (bin.size() % 4) bin.push_back(0);
  if (external) {
    doc["buffers"] = {{{"byteLength", bin.size()}, {"uri", "grid.bin"}}};
    std::ofstream(fs::path(path).parent_path() / "grid.bin", std::ios::binary)
        .write(reinterpret_cast<const char*>(bin.data()), long(bin.size()));
    std::ofstream(path) << doc.dump();
    return nf;
  }
  doc["buffers"] = {{{"byteLength", bin.size()}}};
  gltf::Document d;
  d.json = doc;
  d.buffers.push_back(bin);
  d.from_glb = true;
  EXPECT_TRUE(gltf::save_document(d, path).ok);
  return nf;
}

double normal_kg(const NormalFile& nf, const std::vector<float>& decoded) {
  return frame_error(nf.m.vertex_count, nf.m.target_count(), nf.base_normals.data(), nf.normal_targets.data(),
                     nf.base_normals.data(), decoded.data())
      .kg_pct();
}

TEST(FileOptions, TargetNormalsCompressed) {
  TempDir dir;
  NormalFile nf = make_normal_file(dir.file("n.glb"));
  gltf::FileOptions o;
  o.base = gltf::BaseMode::kRaw;  // keeps the vertex order, so normals compare one to one
  gltf::EncodeReport report;
  ASSERT_TRUE(test::encode_file(dir.file("n.glb"), dir.file("c.glb"), o, &report).ok);
  gltf::Document c;
  ASSERT_TRUE(gltf::load_document(dir.file("c.glb"), &c).ok);
  const Json& prim = c.json["meshes"][0]["primitives"][0];
  const Json& ext = prim["extensions"][gltf::kExtension];
  ASSERT_TRUE(ext["attributes"]["NORMAL"].is_number_integer()) << ext.dump();
  for (const Json& t : prim["targets"]) EXPECT_FALSE(c.json["accessors"][t["NORMAL"].get<size_t>()].contains("bufferView"));
  ASSERT_TRUE(gltf::decode_document(&c).ok);
  std::vector<float> decoded;
  bool present = false;
  ASSERT_TRUE(gltf::read_target_attribute(c, c.json["meshes"][0]["primitives"][0], "NORMAL", nf.m.vertex_count,
                                          &decoded, &present)
                  .ok);
  ASSERT_TRUE(present);
  EXPECT_LE(normal_kg(nf, decoded), o.normal_error_pct);
  EXPECT_GT(normal_kg(nf, decoded), 0.0);  // lossy, so really decoded rather than copied
}

TEST(FileOptions, TargetNormalsKeptOrRecomputed) {
  TempDir dir;
  NormalFile nf = make_normal_file(dir.file("n.glb"));
  {
    gltf::FileOptions o;
    o.base = gltf::BaseMode::kRaw;
    o.target_normals = gltf::TargetNormals::kKeep;
    gltf::EncodeReport report;
    ASSERT_TRUE(test::encode_file(dir.file("n.glb"), dir.file("k.glb"), o, &report).ok);
    gltf::Document k;
    ASSERT_TRUE(gltf::load_document(dir.file("k.glb"), &k).ok);
    std::vector<float> kept;
    bool present = false;
    ASSERT_TRUE(gltf::read_target_attribute(k, k.json["meshes"][0]["primitives"][0], "NORMAL", nf.m.vertex_count,
                                            &kept, &present)
                    .ok);
    EXPECT_EQ(kept, nf.normal_targets);  // bit for bit
    bool noted = false;
    for (const auto& n : report.notes) noted |= n.find("NORMAL kept uncompressed") != std::string::npos;
    EXPECT_TRUE(noted);
  }
  {
    gltf::FileOptions o;
    o.target_normals = gltf::TargetNormals::kRecompute;
    gltf::EncodeReport report;
    ASSERT_TRUE(test::encode_file(dir.file("n.glb"), dir.file("r.glb"), o, &report).ok);
    gltf::Document r;
    ASSERT_TRUE(gltf::load_document(dir.file("r.glb"), &r).ok);
    const Json& prim = r.json["meshes"][0]["primitives"][0];
    EXPECT_EQ(prim["extensions"][gltf::kExtension]["recomputeNormals"], true);
    for (const Json& t : prim["targets"]) EXPECT_FALSE(t.contains("NORMAL"));
    EXPECT_FALSE(report.notes.empty());
  }
}

TEST(FileOptions, FallbackPlaysWithoutThePlugin) {
  TempDir dir;
  NormalFile nf = make_normal_file(dir.file("n.glb"));
  gltf::FileOptions o;
  o.fallback = true;
  gltf::EncodeReport report;
  ASSERT_TRUE(test::encode_file(dir.file("n.glb"), dir.file("f.glb"), o, &report).ok);
  gltf::Document f;
  ASSERT_TRUE(gltf::load_document(dir.file("f.glb"), &f).ok);
  bool required = false;
  for (const Json& e : f.json["extensionsRequired"]) required |= e == gltf::kExtension;
  EXPECT_FALSE(required);
  bool used = false;
  for (const Json& e : f.json["extensionsUsed"]) used |= e == gltf::kExtension;
  EXPECT_TRUE(used);
  const Json& prim = f.json["meshes"][0]["primitives"][0];
  for (const Json& t : prim["targets"]) {
    EXPECT_TRUE(f.json["accessors"][t["POSITION"].get<size_t>()].contains("bufferView"));
    EXPECT_TRUE(f.json["accessors"][t["NORMAL"].get<size_t>()].contains("bufferView"));
  }
  // The plain data is the decoded data: a loader with or without the plugin
  // shows the same frames.
  std::vector<float> plain;
  bool present = false;
  const uint32_t V = uint32_t(f.json["accessors"][prim["attributes"]["POSITION"].get<size_t>()]["count"].get<int>());
  ASSERT_TRUE(gltf::read_target_attribute(f, prim, "POSITION", V, &plain, &present).ok);
  std::vector<gltf::MorphFrames> frames;
  ASSERT_TRUE(gltf::extract_frames(f, &frames).ok);  // follows the dmc stream
  EXPECT_EQ(frames[0].targets, plain);
}

// Re-encoding a dmc file decodes its streams but leaves Draco buffers as
// they are: a primitive the encoder does not recompress keeps its Draco.
TEST(FileOptions, ReencodingKeepsOtherDracoPrimitives) {
  TempDir dir;
  gltf::Document doc;
  ASSERT_TRUE(gltf::load_document(std::string(DMC_SAMPLES_DIR) + "/wave-sheet.glb", &doc).ok);
  Json still = doc.json["meshes"][0]["primitives"][0];
  still.erase("targets");
  // Its own accessors (over the same bytes): shared ones are left as is.
  for (auto it = still["attributes"].begin(); it != still["attributes"].end(); ++it) {
    doc.json["accessors"].push_back(doc.json["accessors"][it->get<size_t>()]);
    *it = doc.json["accessors"].size() - 1;
  }
  if (still.contains("indices")) {
    doc.json["accessors"].push_back(doc.json["accessors"][still["indices"].get<size_t>()]);
    still["indices"] = doc.json["accessors"].size() - 1;
  }
  doc.json["meshes"][0]["primitives"].push_back(still);
  doc.json["meshes"][0].erase("weights");
  doc.json["meshes"][0].erase("extras");
  gltf::FileOptions o;
  o.draco_all = true;
  gltf::EncodeReport report;
  ASSERT_TRUE(gltf::encode_document(&doc, o, &report).ok);
  ASSERT_TRUE(gltf::save_document(doc, dir.file("a.glb")).ok);
  gltf::Document a;
  ASSERT_TRUE(gltf::load_document(dir.file("a.glb"), &a).ok);
  const Json draco_before = a.json["meshes"][0]["primitives"][1]["extensions"][gltf::kDraco];
  ASSERT_TRUE(draco_before.is_object());
  std::vector<uint8_t> bytes_before(a.json["bufferViews"][draco_before["bufferView"].get<size_t>()]["byteLength"].get<size_t>());
  {
    const uint8_t* d;
    size_t n;
    ASSERT_TRUE(gltf::buffer_view_bytes(a, draco_before["bufferView"].get<int>(), &d, &n).ok);
    bytes_before.assign(d, d + n);
  }
  gltf::FileOptions plain;  // no --draco-all this time
  gltf::EncodeReport again;
  ASSERT_TRUE(gltf::encode_document(&a, plain, &again).ok);
  ASSERT_EQ(again.primitives.size(), 1u);
  const Json& kept = a.json["meshes"][0]["primitives"][1]["extensions"][gltf::kDraco];
  ASSERT_TRUE(kept.is_object());
  const uint8_t* d;
  size_t n;
  ASSERT_TRUE(gltf::buffer_view_bytes(a, kept["bufferView"].get<int>(), &d, &n).ok);
  EXPECT_EQ(std::vector<uint8_t>(d, d + n), bytes_before);
  EXPECT_TRUE(a.json["meshes"][0]["primitives"][0]["extensions"].contains(gltf::kExtension));
}

TEST(FileOptions, ExternalBufferGltf) {
  TempDir dir;
  NormalFile nf = make_normal_file(dir.file("grid.gltf"), true);
  gltf::FileOptions o;
  gltf::EncodeReport report;
  ASSERT_TRUE(test::encode_file(dir.file("grid.gltf"), dir.file("out.glb"), o, &report).ok);
  ASSERT_TRUE(test::encode_file(dir.file("grid.gltf"), dir.file("out.gltf"), o, &report).ok);
  for (const char* name : {"out.glb", "out.gltf"}) {
    gltf::Document orig, c;
    ASSERT_TRUE(gltf::load_document(dir.file("grid.gltf"), &orig).ok);
    ASSERT_TRUE(gltf::load_document(dir.file(name), &c).ok);
    EXPECT_EQ(c.json["nodes"][0]["extras"]["kept"], true);
    std::vector<gltf::MorphFrames> fo, fc;
    ASSERT_TRUE(gltf::extract_frames(orig, &fo).ok);
    ASSERT_TRUE(gltf::extract_frames(c, &fc).ok);
    gltf::Comparison cmp;
    ASSERT_TRUE(gltf::compare_frames(fo, fc, &cmp).ok);
    // No clip drives the grid's targets: blendshapes, each target within
    // its bound (1 % of its own motion).
    ASSERT_EQ(report.primitives.size(), 2u);  // the grid, and a target-less primitive Draco-compressed too
    const gltf::PrimitiveReport& p = report.primitives[0];
    EXPECT_EQ(p.kind, gltf::MorphKind::kBlendshapes);
    ASSERT_EQ(cmp.per_primitive.size(), 1u);
    ASSERT_EQ(cmp.per_primitive[0].targets.size(), p.target_bound.size());
    for (size_t t = 0; t < p.target_bound.size(); ++t)
      EXPECT_LE(cmp.per_primitive[0].targets[t].max, p.target_bound[t] * 1.001) << name << " target " << t;
  }
}

std::string realworld(const char* name) { return std::string(DMC_SHARED_DATA_DIR) + "/realworld/" + name; }

// Image bytes (in bufferViews or files) of a document, in image order.
std::vector<std::vector<uint8_t>> images(const gltf::Document& d) {
  std::vector<std::vector<uint8_t>> out;
  const Json& ims = gltf::member(d.json, "images");
  for (size_t i = 0; i < ims.size(); ++i) {
    if (ims[i].contains("bufferView")) {
      const uint8_t* p;
      size_t n;
      EXPECT_TRUE(gltf::buffer_view_bytes(d, ims[i]["bufferView"].get<int>(), &p, &n).ok);
      out.emplace_back(p, p + n);
    } else if (d.uri_images.count(int(i))) {
      out.push_back(d.uri_images.at(int(i)));
    }
  }
  return out;
}

TEST(FileOptions, RealWorldTexturesMaterialsAndSkinsSurvive) {
  for (const char* name : {"flamingo.glb", "parrot.glb", "robot-expressive.glb", "horse.glb"}) {
    if (!test::file_exists(realworld(name))) GTEST_SKIP() << realworld(name) << " not present; skipping";
    TempDir dir;
    gltf::FileOptions o;
    o.draco_all = true;
    gltf::EncodeReport report;
    Status st = test::encode_file(realworld(name), dir.file("out.glb"), o, &report);
    ASSERT_TRUE(st.ok) << name << ": " << st.message;
    gltf::Document in, out;
    ASSERT_TRUE(gltf::load_document(realworld(name), &in).ok);
    ASSERT_TRUE(gltf::load_document(dir.file("out.glb"), &out).ok);
    EXPECT_EQ(images(in).size(), gltf::member(in.json, "images").size()) << name;
    EXPECT_EQ(images(in), images(out)) << name << ": image bytes must pass through untouched";
    for (const char* key : {"materials", "textures", "samplers", "skins", "scenes"})
      EXPECT_EQ(gltf::member(in.json, key).size(), gltf::member(out.json, key).size()) << name << " " << key;
    EXPECT_EQ(gltf::member(in.json, "materials"), gltf::member(out.json, "materials")) << name;
    ASSERT_EQ(gltf::member(in.json, "nodes").size(), gltf::member(out.json, "nodes").size());
    for (size_t n = 0; n < in.json["nodes"].size(); ++n)
      EXPECT_EQ(in.json["nodes"][n].value("name", ""), out.json["nodes"][n].value("name", "")) << name;
    ASSERT_EQ(gltf::member(in.json, "animations").size(), gltf::member(out.json, "animations").size());
    // --draco-all: every triangle primitive is Draco-compressed.
    for (const Json& mesh : out.json["meshes"])
      for (const Json& prim : mesh["primitives"])
        if (prim.value("mode", 4) == 4) {
          EXPECT_TRUE(gltf::member(gltf::member(prim, "extensions"), gltf::kDraco).is_object()) << name;
        }
    std::vector<gltf::MorphFrames> fo, fc;
    ASSERT_TRUE(gltf::extract_frames(in, &fo).ok);
    ASSERT_TRUE(gltf::extract_frames(out, &fc).ok);
    gltf::Comparison cmp;
    ASSERT_TRUE(gltf::compare_frames(fo, fc, &cmp).ok);
    EXPECT_LE(cmp.error.kg_pct(), o.codec.error_pct * 1.001) << name;
  }
}

}  // namespace
}  // namespace dmc
