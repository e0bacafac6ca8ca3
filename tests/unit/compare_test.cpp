// dmc compare: vertex pairing where tools merge, split or reorder vertices,
// per-target errors in POSITION units, gltfpack's outputs, and the small
// command-line points (-q everywhere, --out-dir created, notes in --json).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>

#include "gltf/accessor.h"
#include "gltf/compare.h"
#include "gltf/document.h"
#include "gltf/morph_file.h"

#include "test_files.h"

namespace dmc {
namespace {

namespace fs = std::filesystem;
using gltf::Json;
using gltf::MorphFrames;

std::string sample(const char* name) { return std::string(DMC_SAMPLES_DIR) + "/" + name; }
std::string realworld(const std::string& name) { return std::string(DMC_SHARED_DATA_DIR) + "/realworld/" + name; }
std::string gltfpack() { return std::string(DMC_SAMPLES_DIR) + "/../viewer-sample/node_modules/.bin/gltfpack"; }

using test::TempDir;

using test::run;

// An n x n grid whose last column is a seam: its vertices are copies of the
// first column's (as a UV seam on a closed surface makes them), so the
// original holds duplicates with identical trajectories. Three targets: two
// waves and one that does not move.
MorphFrames seam_grid(int n = 12, float x0 = 0) {
  MorphFrames f;
  f.target_count = 3;
  auto id = [&](int x, int y) { return uint32_t(y * (n + 1) + x); };
  for (int y = 0; y < n; ++y)
    for (int x = 0; x <= n; ++x) {
      float a = 6.2831853f * float(x % n) / float(n);
      f.base.insert(f.base.end(), {x0 + std::cos(a), 0.1f * float(y), std::sin(a)});
    }
  f.vertex_count = uint32_t(f.base.size() / 3);
  for (int y = 0; y + 1 < n; ++y)
    for (int x = 0; x < n; ++x)
      f.triangles.insert(f.triangles.end(), {id(x, y), id(x, y + 1), id(x + 1, y), id(x + 1, y), id(x, y + 1), id(x + 1, y + 1)});
  f.targets.assign(size_t(f.target_count) * f.vertex_count * 3, 0.0f);
  for (uint32_t t = 0; t < 2; ++t)
    for (uint32_t v = 0; v < f.vertex_count; ++v) {
      const float* p = &f.base[3 * v];
      f.targets[(t * f.vertex_count + v) * 3 + 1] = 0.05f * std::sin(3 * p[0] + 2 * p[2] + float(t)) + 0.01f * p[1];
      f.targets[(t * f.vertex_count + v) * 3 + 0] = 0.02f * float(t + 1) * p[2];
    }
  return f;
}

// The same primitive with its vertices renumbered: new vertex i is old
// vertex order[i] (entries may repeat, for splits, or be missing, for
// merges); |remap| gives each old vertex's new number for the triangles.
MorphFrames renumber(const MorphFrames& f, const std::vector<uint32_t>& order, const std::vector<uint32_t>& remap) {
  MorphFrames g = f;
  g.vertex_count = uint32_t(order.size());
  g.base.clear();
  for (uint32_t o : order) g.base.insert(g.base.end(), &f.base[3 * o], &f.base[3 * o] + 3);
  g.targets.assign(size_t(f.target_count) * g.vertex_count * 3, 0.0f);
  for (uint32_t t = 0; t < f.target_count; ++t)
    for (uint32_t v = 0; v < g.vertex_count; ++v)
      for (int a = 0; a < 3; ++a)
        g.targets[(t * g.vertex_count + v) * 3 + a] = f.targets[(t * f.vertex_count + order[v]) * 3 + a];
  for (uint32_t& i : g.triangles) i = remap[i];
  return g;
}

// gltfpack: duplicates merged into their first copy, the rest kept in order.
MorphFrames merge_duplicates(const MorphFrames& f) {
  std::vector<uint32_t> order, remap(f.vertex_count);
  for (uint32_t v = 0; v < f.vertex_count; ++v) {
    uint32_t same = UINT32_MAX;
    for (uint32_t u = 0; u < v && same == UINT32_MAX; ++u) {
      bool eq = std::equal(&f.base[3 * u], &f.base[3 * u] + 3, &f.base[3 * v]);
      for (uint32_t t = 0; t < f.target_count && eq; ++t)
        eq = std::equal(&f.targets[(t * f.vertex_count + u) * 3], &f.targets[(t * f.vertex_count + u) * 3] + 3,
                        &f.targets[(t * f.vertex_count + v) * 3]);
      if (eq) same = u;
    }
    if (same != UINT32_MAX) {
      remap[v] = remap[same];
      continue;
    }
    remap[v] = uint32_t(order.size());
    order.push_back(v);
  }
  return renumber(f, order, remap);
}

// Draco: vertex |v| appears a second time, at the end, and the triangles
// after the first half use the copy.
MorphFrames split_vertex(const MorphFrames& f, uint32_t v) {
  std::vector<uint32_t> order(f.vertex_count), remap(f.vertex_count);
  for (uint32_t i = 0; i < f.vertex_count; ++i) order[i] = remap[i] = i;
  order.push_back(v);
  MorphFrames g = renumber(f, order, remap);
  for (size_t i = g.triangles.size() / 2; i < g.triangles.size(); ++i)
    if (g.triangles[i] == v) g.triangles[i] = g.vertex_count - 1;
  return g;
}

// A vertex no triangle uses, appended, near vertex |v|: exporters leave
// them, Draco and gltfpack drop them.
MorphFrames with_unreferenced_vertex(const MorphFrames& f, uint32_t v) {
  std::vector<uint32_t> order(f.vertex_count), remap(f.vertex_count);
  for (uint32_t i = 0; i < f.vertex_count; ++i) order[i] = remap[i] = i;
  order.push_back(v);
  MorphFrames g = renumber(f, order, remap);
  g.base[3 * (g.vertex_count - 1) + 1] += 0.05f;
  return g;
}

// gltfpack's vertex fetch order on a mesh already almost in that order: a
// short run of vertices moves by one place, the count stays.
MorphFrames shift_run(const MorphFrames& f, uint32_t first, uint32_t length) {
  std::vector<uint32_t> order(f.vertex_count), remap(f.vertex_count);
  for (uint32_t i = 0; i < f.vertex_count; ++i) order[i] = i;
  std::rotate(order.begin() + first, order.begin() + first + 1, order.begin() + first + length);
  for (uint32_t i = 0; i < f.vertex_count; ++i) remap[order[i]] = i;
  return renumber(f, order, remap);
}

// Two primitives' vertices and triangles in one, as gltfpack merges meshes.
MorphFrames concatenate(const MorphFrames& a, const MorphFrames& b) {
  MorphFrames g = a;
  g.vertex_count = a.vertex_count + b.vertex_count;
  g.base.insert(g.base.end(), b.base.begin(), b.base.end());
  g.targets.clear();
  for (uint32_t t = 0; t < a.target_count; ++t) {
    g.targets.insert(g.targets.end(), a.targets.begin() + t * a.vertex_count * 3, a.targets.begin() + (t + 1) * a.vertex_count * 3);
    g.targets.insert(g.targets.end(), b.targets.begin() + t * b.vertex_count * 3, b.targets.begin() + (t + 1) * b.vertex_count * 3);
  }
  for (uint32_t i : b.triangles) g.triangles.push_back(i + a.vertex_count);
  return g;
}

struct Layout {
  const char* name;
  std::function<void(std::vector<MorphFrames>* orig, std::vector<MorphFrames>* cand)> make;
};
std::string layout_name(const testing::TestParamInfo<Layout>& i) { return i.param.name; }
void PrintTo(const Layout& l, std::ostream* os) { *os << l.name; }

void expect_exact(const std::vector<MorphFrames>& orig, const std::vector<MorphFrames>& cand) {
  ASSERT_NE(orig[0].vertex_count, 0u);
  gltf::Comparison c;
  Status st = gltf::compare_frames(orig, cand, &c);
  ASSERT_TRUE(st.ok) << st.message;
  EXPECT_EQ(c.error.kg_pct(), 0.0);
  EXPECT_EQ(c.error.max_error, 0.0);
  EXPECT_EQ(c.primitives, orig.size());
}

// Several original vertices with one trajectory map to one candidate vertex:
// each is exact, so the error is zero.
class MergedDuplicates : public testing::TestWithParam<Layout> {};
TEST_P(MergedDuplicates, ExactTrajectoriesGiveZeroError) {
  std::vector<MorphFrames> orig, cand;
  GetParam().make(&orig, &cand);
  ASSERT_LT(cand[0].vertex_count, orig[0].vertex_count + (orig.size() > 1 ? orig[1].vertex_count : 0));
  expect_exact(orig, cand);
}
INSTANTIATE_TEST_SUITE_P(
    Compare, MergedDuplicates,
    testing::Values(
        Layout{"FewerVertices",
               [](std::vector<MorphFrames>* o, std::vector<MorphFrames>* c) {
                 o->push_back(seam_grid());
                 c->push_back(merge_duplicates((*o)[0]));
               }},
        // gltfpack's default output of an avatar: both eyes, duplicates
        // merged, in one primitive.
        Layout{"AcrossMeshes",
               [](std::vector<MorphFrames>* o, std::vector<MorphFrames>* c) {
                 o->push_back(seam_grid(12, 0));
                 o->push_back(seam_grid(12, 3));
                 (*o)[1].mesh = 1;
                 c->push_back(merge_duplicates(concatenate((*o)[0], (*o)[1])));
               }}),
    layout_name);

// One original vertex appears several times in the candidate (Draco's
// Edgebreaker splits non-manifold vertices and seams).
class SplitDuplicates : public testing::TestWithParam<Layout> {};
TEST_P(SplitDuplicates, ExactTrajectoriesGiveZeroError) {
  std::vector<MorphFrames> orig, cand;
  GetParam().make(&orig, &cand);
  expect_exact(orig, cand);
}
INSTANTIATE_TEST_SUITE_P(
    Compare, SplitDuplicates,
    testing::Values(
        Layout{"MoreVertices",
               [](std::vector<MorphFrames>* o, std::vector<MorphFrames>* c) {
                 o->push_back(seam_grid());
                 c->push_back(split_vertex(split_vertex((*o)[0], 30), 31));
               }},
        // Draco also drops the vertex nothing draws: the counts agree, and on
        // a mesh this size pairing by index is off by less than 1 % KG.
        Layout{"UnreferencedDropped",
               [](std::vector<MorphFrames>* o, std::vector<MorphFrames>* c) {
                 o->push_back(with_unreferenced_vertex(seam_grid(48), 30));
                 c->push_back(split_vertex(seam_grid(48), 30));
               }}),
    layout_name);

// The robot of ../shared/data reordered by gltfpack: same count, a few
// vertices of a mesh of thousands moved by one place, so that pairing by
// index is off by less than 1 % KG.
TEST(Compare, ReorderedRunGivesZeroError) {
  MorphFrames o = seam_grid(48);
  expect_exact({o}, {shift_run(o, 20, 3)});
}

// One target perturbed by a known amount at one vertex; the zero-motion
// target too.
TEST(Compare, PerTargetErrorsOfAKnownPerturbation) {
  MorphFrames o = seam_grid();
  o.mesh = 4;
  MorphFrames c = split_vertex(o, 17);  // matched by trajectory, not by index
  const uint32_t V = c.vertex_count, v = 50;
  c.targets[(1 * V + v) * 3 + 1] += 0.004f;
  c.targets[(2 * V + v) * 3 + 2] -= 0.002f;
  gltf::Comparison r;
  ASSERT_TRUE(gltf::compare_frames({o}, {c}, &r).ok);
  ASSERT_EQ(r.per_primitive.size(), 1u);
  const gltf::PrimitiveComparison& p = r.per_primitive[0];
  EXPECT_EQ(p.mesh, 4);
  ASSERT_EQ(p.targets.size(), 3u);
  double motion = 0;
  for (uint32_t u = 0; u < o.vertex_count; ++u) {
    const float* d = &o.targets[(1 * o.vertex_count + u) * 3];
    motion = std::max(motion, std::sqrt(double(d[0]) * d[0] + double(d[1]) * d[1] + double(d[2]) * d[2]));
  }
  EXPECT_EQ(p.targets[0].max, 0.0);
  EXPECT_NEAR(p.targets[1].max, 0.004, 1e-8);
  EXPECT_NEAR(p.targets[1].rms, 0.004 / std::sqrt(double(o.vertex_count)), 1e-9);
  EXPECT_NEAR(p.targets[1].max_displacement, motion, 1e-9);
  EXPECT_NEAR(p.targets[1].max_relative(), 0.004 / motion, 1e-8);
  EXPECT_EQ(p.targets[2].max_displacement, 0.0);
  EXPECT_NEAR(p.targets[2].max, 0.002, 1e-8);
  EXPECT_TRUE(std::isnan(p.targets[2].max_relative()));
  EXPECT_EQ(p.base_max_error, 0.0);
  EXPECT_NEAR(r.error.max_error, 0.004, 1e-8);
  EXPECT_EQ(p.worst_target(), 1);
  EXPECT_EQ(r.worst_primitive(), 0);
}

// KHR_mesh_quantization: the candidate stores positions in other units and
// a node transform maps them back; errors are in the original's units.
TEST(Compare, QuantisedCandidateIsMappedIntoOriginalUnits) {
  MorphFrames o = seam_grid();
  const double scale = 1.0 / 4096, shift[3] = {-1.5, 0.25, 2};
  MorphFrames c = o;
  for (uint32_t v = 0; v < c.vertex_count; ++v)
    for (int a = 0; a < 3; ++a) c.base[3 * v + a] = float(std::round((o.base[3 * v + a] - shift[a]) / scale));
  for (float& t : c.targets) t = float(std::round(t / scale));
  c.transform[0] = c.transform[5] = c.transform[10] = scale;
  for (int a = 0; a < 3; ++a) c.transform[12 + a] = shift[a];
  c.targets[(0 * c.vertex_count + 7) * 3] += 10;  // ten steps
  gltf::Comparison r;
  ASSERT_TRUE(gltf::compare_frames({o}, {c}, &r).ok);
  const gltf::PrimitiveComparison& p = r.per_primitive[0];
  EXPECT_LE(p.base_max_error, 0.87 * scale);  // rounding to the step: at most half a step per axis
  EXPECT_NEAR(p.targets[0].max, 10 * scale, 2 * scale);
  EXPECT_LE(p.targets[1].max, 0.87 * scale);  // the target's own rounding; the base's is not counted
  EXPECT_LT(r.error.kg_pct(), 0.1);
}

// Matching picks the candidate primitive that follows the original, not the
// one at the same index: gltfpack renumbers and merges meshes.
TEST(Compare, PrimitivesMatchByContentNotIndex) {
  MorphFrames a = seam_grid(12, 0), b = seam_grid(8, 5);
  a.mesh = 0;
  b.mesh = 1;
  MorphFrames cb = b, ca = shift_run(a, 3, 5);
  cb.mesh = 0;
  ca.mesh = 1;
  gltf::Comparison r;
  ASSERT_TRUE(gltf::compare_frames({a, b}, {cb, ca}, &r).ok);
  ASSERT_EQ(r.per_primitive.size(), 2u);
  EXPECT_EQ(r.per_primitive[0].candidate_mesh, 1);
  EXPECT_EQ(r.per_primitive[1].candidate_mesh, 0);
  EXPECT_EQ(r.error.max_error, 0.0);
}

// ---- Files: JSON shape, real gltfpack outputs, command-line points.

// A copy of |in| with target |t|'s POSITION at vertex |v| moved by |d| in y.
void write_perturbed(const std::string& in, const std::string& out, uint32_t t, uint32_t v, float d) {
  gltf::Document doc;
  ASSERT_TRUE(gltf::load_document(in, &doc).ok);
  const Json& prim = doc.json["meshes"][0]["primitives"][0];
  const Json& acc = doc.json["accessors"][prim["targets"][t]["POSITION"].get<size_t>()];
  ASSERT_FALSE(acc.contains("sparse"));
  const Json& view = doc.json["bufferViews"][acc["bufferView"].get<size_t>()];
  size_t stride = view.value("byteStride", size_t(12));
  size_t at = view.value("byteOffset", size_t(0)) + acc.value("byteOffset", size_t(0)) + v * stride + 4;
  float* y = reinterpret_cast<float*>(&doc.buffers[view["buffer"].get<size_t>()][at]);
  *y += d;
  ASSERT_TRUE(gltf::save_document(doc, out).ok);
}

TEST(Cli, CompareJsonGivesPerTargetErrors) {
  TempDir dir;
  const std::string in = sample("blob-moon.glb"), out = dir.file("p.glb");
  write_perturbed(in, out, 5, 100, 0.01f);
  std::string text;
  ASSERT_EQ(run("compare " + in + " " + out + " --json", &text), 0);
  Json j = Json::parse(text);
  for (const char* key : {"kg_error_pct", "max_error", "base_max_error", "worst_target", "compared"})
    EXPECT_TRUE(j.contains(key)) << key;
  ASSERT_EQ(j["compared"].size(), 1u);
  const Json& p = j["compared"][0];
  const Json& targets = p["targets"];
  ASSERT_EQ(targets.size(), 39u);
  gltf::Document doc;
  ASSERT_TRUE(gltf::load_document(in, &doc).ok);
  const Json& names = doc.json["meshes"][0]["extras"]["targetNames"];
  for (size_t t = 0; t < targets.size(); ++t) {
    SCOPED_TRACE(t);
    for (const char* key : {"index", "name", "rms", "max", "max_relative"}) EXPECT_TRUE(targets[t].contains(key)) << key;
    EXPECT_EQ(targets[t]["index"], t);
    EXPECT_EQ(targets[t]["name"], names[t]);
    if (t != 5) {
      EXPECT_EQ(targets[t]["max"].get<double>(), 0.0);
    }
  }
  EXPECT_NEAR(targets[5]["max"].get<double>(), 0.01, 1e-6);
  EXPECT_NEAR(targets[5]["max_relative"].get<double>(), 0.01 / targets[5]["max_displacement"].get<double>(), 1e-6);
  EXPECT_NEAR(j["max_error"].get<double>(), 0.01, 1e-6);
  EXPECT_EQ(j["worst_target"]["index"], 5);
  EXPECT_EQ(j["worst_target"]["name"], names[5]);
  ASSERT_EQ(run("compare " + in + " " + out, &text), 0);
  EXPECT_NE(text.find("worst target: mesh 0 primitive 0 target 5 '" + names[5].get<std::string>() + "'"), std::string::npos)
      << text;
}

// A target that does not move has no relative error: null, with the
// absolute one still given.
TEST(Cli, CompareJsonZeroMotionTargetIsNull) {
  gltf::Document doc;
  ASSERT_TRUE(gltf::load_document(sample("blob-moon.glb"), &doc).ok);
  Json& acc = doc.json["accessors"][doc.json["meshes"][0]["primitives"][0]["targets"][0]["POSITION"].get<size_t>()];
  acc.erase("bufferView");  // no data: all zeros
  acc.erase("byteOffset");
  acc["min"] = {0, 0, 0};
  acc["max"] = {0, 0, 0};
  TempDir dir;
  ASSERT_TRUE(gltf::save_document(doc, dir.file("z.glb")).ok);
  std::string text;
  ASSERT_EQ(run("compare " + dir.file("z.glb") + " " + dir.file("z.glb") + " --json", &text), 0);
  const Json t = Json::parse(text)["compared"][0]["targets"][0];
  EXPECT_TRUE(t["max_relative"].is_null()) << t.dump();
  EXPECT_EQ(t["max"].get<double>(), 0.0);
}

TEST(Cli, QuietOnEveryCommand) {
  TempDir dir;
  const std::string in = sample("wave-sheet.glb"), c = dir.file("c.glb");
  std::string out;
  ASSERT_EQ(run("encode " + in + " -o " + c + " -q", &out), 0);
  EXPECT_EQ(out, "");
  EXPECT_EQ(run("decode " + c + " -o " + dir.file("d.glb") + " -q", &out), 0);
  EXPECT_EQ(out, "");
  EXPECT_TRUE(fs::exists(dir.file("d.glb")));
  EXPECT_EQ(run("compare " + in + " " + c + " -q", &out), 0);
  EXPECT_EQ(out, "");
  EXPECT_EQ(run("info " + c + " --quiet", &out), 0);
  EXPECT_EQ(out, "");
  EXPECT_EQ(run("compare " + in + " " + dir.file("missing.glb") + " -q"), 2);  // failures still fail
}

TEST(Cli, OutDirIsCreated) {
  TempDir dir;
  const std::string out = dir.file("new/deeper");
  ASSERT_EQ(run("encode " + sample("wave-sheet.glb") + " --out-dir " + out + " -q"), 0);
  EXPECT_TRUE(fs::exists(out + "/wave-sheet.glb"));
  {
    std::FILE* f = std::fopen(dir.file("plain").c_str(), "wb");
    std::fclose(f);
  }
  EXPECT_EQ(run("encode " + sample("wave-sheet.glb") + " --out-dir " + dir.file("plain") + " -q"), 1);
}

// The notes of --json are the ones the text output prints.
TEST(Cli, JsonNotesMatchTheText) {
  TempDir dir;
  {
    std::FILE* f = std::fopen(dir.file("empty.gltf").c_str(), "wb");
    std::fputs(R"({"asset":{"version":"2.0"},"scenes":[{"nodes":[0]}],"nodes":[{"name":"empty"}]})", f);
    std::fclose(f);
  }
  std::string text, json;
  ASSERT_EQ(run("encode " + dir.file("empty.gltf") + " -o " + dir.file("a.glb"), &text), 0);
  ASSERT_EQ(run("encode " + dir.file("empty.gltf") + " -o " + dir.file("b.glb") + " --json", &json), 0);
  std::vector<std::string> printed;
  for (size_t at = text.find("note: "); at != std::string::npos; at = text.find("note: ", at + 1))
    printed.push_back(text.substr(at + 6, text.find('\n', at) - at - 6));
  ASSERT_FALSE(printed.empty()) << text;
  EXPECT_EQ(Json::parse(json)["notes"].get<std::vector<std::string>>(), printed);
}

// The float32 values of accessor |index|, in place (tightly packed, no
// sparse part).
float* accessor_data(gltf::Document* doc, int index, size_t floats) {
  const Json& acc = doc->json["accessors"][size_t(index)];
  const Json& view = doc->json["bufferViews"][acc["bufferView"].get<size_t>()];
  EXPECT_FALSE(acc.contains("sparse"));
  EXPECT_EQ(view.value("byteStride", size_t(0)) % (floats * 4), 0u);
  size_t at = view.value("byteOffset", size_t(0)) + acc.value("byteOffset", size_t(0));
  return reinterpret_cast<float*>(&doc->buffers[view["buffer"].get<size_t>()][at]);
}

// A skinned mesh's node transform is ignored by viewers: a tool that stores
// positions in other units puts the way back into the inverse bind
// matrices, and compare follows the skin, not the node.
TEST(Compare, SkinnedCandidateIsMappedThroughItsSkin) {
  gltf::Document orig, cand;
  ASSERT_TRUE(gltf::load_document(sample("skinned-face.glb"), &orig).ok);
  cand = orig;
  const double s = 1.0 / 1024, t[3] = {0.1, 0.5, -0.2};
  for (const Json& prim : cand.json["meshes"][0]["primitives"]) {
    const size_t V = cand.json["accessors"][prim["attributes"]["POSITION"].get<size_t>()]["count"].get<size_t>();
    float* p = accessor_data(&cand, prim["attributes"]["POSITION"].get<int>(), 3);
    for (size_t i = 0; i < 3 * V; ++i) p[i] = float((p[i] - t[i % 3]) / s);
    for (const Json& target : prim["targets"]) {
      float* d = accessor_data(&cand, target["POSITION"].get<int>(), 3);
      for (size_t i = 0; i < 3 * V; ++i) d[i] = float(d[i] / s);
    }
  }
  const Json& skin = cand.json["skins"][0];
  float* ibm = accessor_data(&cand, skin["inverseBindMatrices"].get<int>(), 16);
  for (size_t j = 0; j < skin["joints"].size(); ++j) {  // IBM' = IBM x (translate t, scale s)
    float* m = ibm + 16 * j;
    for (int r = 0; r < 4; ++r) {
      m[12 + r] = float(m[r] * t[0] + m[4 + r] * t[1] + m[8 + r] * t[2] + m[12 + r]);
      for (int c = 0; c < 3; ++c) m[4 * c + r] = float(m[4 * c + r] * s);
    }
  }
  cand.json["nodes"][0]["scale"] = {3, 3, 3};  // ignored by viewers, and by compare
  gltf::Comparison c;
  Status st = gltf::compare_documents(orig, cand, &c);
  ASSERT_TRUE(st.ok) << st.message;
  ASSERT_EQ(c.per_primitive.size(), 2u);
  EXPECT_LT(c.error.max_error, 1e-6);  // float rounding of the stored values
  EXPECT_LT(c.error.kg_pct(), 1e-4);
}

// ---- gltfpack's outputs of the real-world files.

struct PackCase {
  const char* name;
  const char* file;   // under ../shared/data/realworld
  const char* flags;  // gltfpack options
  double max_kg;      // what its quantisation allows
};
std::string pack_name(const testing::TestParamInfo<PackCase>& i) { return i.param.name; }
void PrintTo(const PackCase& c, std::ostream* os) { *os << c.file << " " << (*c.flags ? c.flags : "(default)"); }

class GltfpackOutput : public testing::TestWithParam<PackCase> {};
TEST_P(GltfpackOutput, ComparesEveryMorphPrimitive) {
  const PackCase& pc = GetParam();
  const std::string in = realworld(pc.file);
  if (!fs::exists(in)) GTEST_SKIP() << in << " absent";
  if (!fs::exists(gltfpack())) GTEST_SKIP() << gltfpack() << " absent (npm ci in viewer-sample)";
  TempDir dir;
  const std::string out = dir.file("p.glb");
  std::string cmd = gltfpack() + " -i '" + in + "' -o '" + out + "' " + pc.flags + " >/dev/null 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  gltf::Document orig, cand;
  ASSERT_TRUE(gltf::load_document(in, &orig).ok);
  ASSERT_TRUE(gltf::load_document(out, &cand).ok);
  gltf::Comparison c;
  Status st = gltf::compare_documents(orig, cand, &c);
  ASSERT_TRUE(st.ok) << st.message;
  std::vector<MorphFrames> fo;
  ASSERT_TRUE(gltf::extract_frames(orig, &fo).ok);
  ASSERT_EQ(c.per_primitive.size(), fo.size());
  for (size_t i = 0; i < fo.size(); ++i) {
    std::vector<uint8_t> drawn(fo[i].vertex_count, 0);
    for (uint32_t v : fo[i].triangles) drawn[v] = 1;
    EXPECT_EQ(c.per_primitive[i].vertices, uint32_t(std::count(drawn.begin(), drawn.end(), 1))) << i;
    EXPECT_EQ(c.per_primitive[i].targets.size(), fo[i].target_count);
  }
  EXPECT_LE(c.error.kg_pct(), pc.max_kg);
  // The quantisation step bounds the error: 14 bits over the largest
  // extent (gltfpack's default) or float rounding without quantisation.
  double lo = 1e300, hi = -1e300;
  for (const MorphFrames& f : fo)
    for (float x : f.base) lo = std::min(lo, double(x)), hi = std::max(hi, double(x));
  const double bound = std::string(pc.flags).find("-noq") != std::string::npos ? 1e-6 * (hi - lo) : 4 * (hi - lo) / 16384;
  EXPECT_LE(c.error.max_error, bound);
}
INSTANTIATE_TEST_SUITE_P(
    RealWorld, GltfpackOutput,
    testing::Values(PackCase{"AvatarDefault", "avatar-visemes.glb", "", 0.2},
                    PackCase{"AvatarVp14", "avatar-visemes.glb", "-cc -af 0 -vp 14 -kn", 0.2},
                    PackCase{"AvatarUnquantised", "avatar-visemes.glb", "-noq", 1e-5},
                    PackCase{"RobotUnquantised", "robot-expressive.glb", "-noq", 1e-5},
                    PackCase{"RobotDefault", "robot-expressive.glb", "", 0.2},
                    PackCase{"HorseDefault", "horse.glb", "", 0.2},
                    PackCase{"MorphStressTestDefault", "MorphStressTest/MorphStressTest.gltf", "", 0.2}),
    pack_name);

}  // namespace
}  // namespace dmc
