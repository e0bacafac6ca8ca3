// Real web assets: whole files compressed by default, skin weights kept
// valid, no dead bytes, blendshapes bounded per target, --max-error, input
// sizes of .gltf files and gltfpack output run through dmc.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "gltf/accessor.h"
#include "gltf/base_mesh.h"
#include "gltf/compare.h"
#include "gltf/document.h"
#include "gltf/encode_file.h"
#include "gltf/meshopt_input.h"
#include "gltf/morph_file.h"
#include "gltf/morph_kind.h"
#include "test_files.h"
#include "test_meshes.h"

namespace dmc {
namespace {

namespace fs = std::filesystem;
using gltf::Json;

using test::TempDir;

std::string sample(const char* name) { return std::string(DMC_SAMPLES_DIR) + "/" + name; }
std::string realworld(const char* name) { return std::string(DMC_SHARED_DATA_DIR) + "/realworld/" + name; }

// Every primitive of the default output is compressed: Draco for the
// geometry (target-less primitives included), no mesh attribute left as
// plain data. --keep-static (draco_all off) leaves target-less ones raw.
TEST(WholeFile, EveryPrimitiveCompressedByDefault) {
  TempDir dir;
  gltf::EncodeReport report;
  ASSERT_TRUE(test::encode_file(sample("skinned-face.glb"), dir.file("out.glb"), gltf::FileOptions(), &report).ok);
  gltf::Document out;
  ASSERT_TRUE(gltf::load_document(dir.file("out.glb"), &out).ok);
  int primitives = 0;
  for (const Json& mesh : out.json["meshes"])
    for (const Json& prim : mesh["primitives"]) {
      ++primitives;
      EXPECT_TRUE(prim["extensions"].contains(gltf::kDraco));
      for (auto it = prim["attributes"].begin(); it != prim["attributes"].end(); ++it)
        EXPECT_FALSE(out.json["accessors"][it->get<size_t>()].contains("bufferView")) << it.key();
    }
  EXPECT_EQ(primitives, 3);

  gltf::FileOptions keep;
  keep.draco_all = false;
  ASSERT_TRUE(test::encode_file(sample("skinned-face.glb"), dir.file("keep.glb"), keep, &report).ok);
  gltf::Document k;
  ASSERT_TRUE(gltf::load_document(dir.file("keep.glb"), &k).ok);
  EXPECT_FALSE(gltf::member(k.json["meshes"][1]["primitives"][0], "extensions").contains(gltf::kDraco));
}

// Float skin weights go through Draco as normalised integers whose sum is
// exactly one for every vertex that had weights summing to one.
TEST(WholeFile, SkinWeightsStayNormalised) {
  for (const std::string& in : {sample("skinned-face.glb"), realworld("avatar-visemes.glb")}) {
    if (!test::file_exists(in)) {
      std::printf("%s not present; skipping it\n", in.c_str());
      continue;
    }
    TempDir dir;
    gltf::EncodeReport report;
    ASSERT_TRUE(test::encode_file(in, dir.file("out.glb"), gltf::FileOptions(), &report).ok);
    gltf::Document out, orig;
    ASSERT_TRUE(gltf::load_document(dir.file("out.glb"), &out).ok);
    ASSERT_TRUE(gltf::load_document(in, &orig).ok);
    size_t checked = 0;
    for (size_t m = 0; m < out.json["meshes"].size(); ++m)
      for (size_t p = 0; p < out.json["meshes"][m]["primitives"].size(); ++p) {
        gltf::BaseMesh b, o;
        ASSERT_TRUE(gltf::read_base_mesh(out, out.json["meshes"][m]["primitives"][p], &b).ok);
        ASSERT_TRUE(gltf::read_base_mesh(orig, orig.json["meshes"][m]["primitives"][p], &o).ok);
        const gltf::VertexAttribute* w = b.find("WEIGHTS_0");
        if (!w) continue;
        EXPECT_TRUE(w->normalized);
        EXPECT_EQ(w->component_type, 5121);
        for (uint32_t v = 0; v < b.vertex_count; ++v) {
          double sum = 0;
          for (int c = 0; c < 4; ++c) sum += w->values[size_t(v) * 4 + c];
          EXPECT_EQ(sum, 255.0) << in << " mesh " << m << " vertex " << v;
        }
        ++checked;
      }
    EXPECT_GT(checked, 0u) << in;
  }
}

// Bytes of a view that only accessors use, covered by those accessors.
uint64_t covered(const Json& root, size_t view) {
  std::vector<std::pair<uint64_t, uint64_t>> r;
  for (const Json& a : root["accessors"]) {
    if (!a.contains("bufferView") || a["bufferView"].get<size_t>() != view) continue;
    static const std::map<std::string, int> n = {{"SCALAR", 1}, {"VEC2", 2}, {"VEC3", 3}, {"VEC4", 4}, {"MAT4", 16}};
    int ct = a["componentType"].get<int>();
    uint64_t size = ct <= 5121 ? 1 : ct <= 5123 ? 2 : 4, elem = size * n.at(a["type"].get<std::string>());
    uint64_t stride = root["bufferViews"][view].value("byteStride", elem), count = a["count"].get<uint64_t>();
    uint64_t off = a.value("byteOffset", uint64_t(0));
    r.emplace_back(off, off + (count ? stride * (count - 1) + elem : 0));
  }
  std::sort(r.begin(), r.end());
  uint64_t total = 0, end = 0;
  for (auto [b, e] : r) {
    b = std::max(b, end);
    if (e > b) total += e - b;
    end = std::max(end, e);
  }
  return total;
}

// Nothing in the output's buffer is referenced by nothing: a view shared by
// several primitives (one index buffer for a whole avatar) keeps only what
// its remaining accessors use once some primitives moved into Draco.
TEST(WholeFile, NoBytesReferencedByNothing) {
  for (const std::string& in : {sample("skinned-face.glb"), realworld("avatar-visemes.glb")}) {
    if (!test::file_exists(in)) {
      std::printf("%s not present; skipping it\n", in.c_str());
      continue;
    }
    TempDir dir;
    gltf::EncodeReport report;
    gltf::FileOptions keep;  // raw primitives left, so that views stay shared
    keep.draco_all = false;
    for (const gltf::FileOptions& o : {gltf::FileOptions(), keep}) {
      ASSERT_TRUE(test::encode_file(in, dir.file("out.glb"), o, &report).ok);
      gltf::Document out;
      ASSERT_TRUE(gltf::load_document(dir.file("out.glb"), &out).ok);
      const Json& root = out.json;
      std::set<size_t> other;  // views something else than an accessor refers to
      for (const Json& im : gltf::member(root, "images"))
        if (im.contains("bufferView")) other.insert(im["bufferView"].get<size_t>());
      for (const Json& a : gltf::member(root, "accessors"))
        if (a.contains("sparse")) {
          other.insert(a["sparse"]["indices"]["bufferView"].get<size_t>());
          other.insert(a["sparse"]["values"]["bufferView"].get<size_t>());
        }
      uint64_t used = 0, views = root["bufferViews"].size();
      for (size_t v = 0; v < views; ++v) {
        uint64_t length = root["bufferViews"][v]["byteLength"].get<uint64_t>();
        uint64_t c = covered(root, v);
        // Views of extension data (Draco, dmc) and images are used whole.
        used += c == 0 || other.count(v) ? length : c;
      }
      uint64_t buffer = root["buffers"][0]["byteLength"].get<uint64_t>();
      EXPECT_LE(buffer, used + 4 * views) << in << (o.draco_all ? "" : " --keep-static");
    }
  }
}

// A small target keeps its own shape: every target of a blendshape file
// within 1 % of its own largest displacement, measured on the decoded file,
// the one at 1 % of the jaw's amplitude included.
TEST(Blendshapes, SmallTargetKeepsItsShape) {
  TempDir dir;
  gltf::EncodeReport report;
  ASSERT_TRUE(test::encode_file(sample("skinned-face.glb"), dir.file("out.glb"), gltf::FileOptions(), &report).ok);
  gltf::Document orig, out;
  ASSERT_TRUE(gltf::load_document(sample("skinned-face.glb"), &orig).ok);
  ASSERT_TRUE(gltf::load_document(dir.file("out.glb"), &out).ok);
  gltf::Comparison c;
  ASSERT_TRUE(gltf::compare_documents(orig, out, &c).ok);
  ASSERT_EQ(c.per_primitive.size(), 2u);
  double smallest = 1e300;
  for (const auto& p : c.per_primitive)
    for (const auto& t : p.targets) {
      if (t.max_displacement == 0) continue;  // the eyes do not move with the jaw
      smallest = std::min(smallest, t.max_displacement);
      EXPECT_LE(t.max_relative(), 0.01) << p.name << " " << t.name;
    }
  double largest = 0;
  for (const auto& p : c.per_primitive)
    for (const auto& t : p.targets) largest = std::max(largest, t.max_displacement);
  EXPECT_LT(smallest, 0.02 * largest);  // the sample does have a small target
  for (const auto& p : report.primitives)
    if (!p.target_extent.empty()) {
      EXPECT_EQ(p.kind, gltf::MorphKind::kBlendshapes);
    }
}

// --max-error D: every vertex of every target, at weight 1 with the base
// as loaders decode it, within D, for blendshapes and frame sequences
// alike, as dmc compare measures it on the written file.
TEST(Blendshapes, MaxErrorBoundHolds) {
  for (const char* name : {"skinned-face.glb", "bending-tube.glb"}) {
    gltf::Document orig;
    ASSERT_TRUE(gltf::load_document(sample(name), &orig).ok);
    std::vector<gltf::MorphFrames> frames;
    ASSERT_TRUE(gltf::extract_frames(orig, &frames).ok);
    std::vector<float> all;
    for (const auto& f : frames) all.insert(all.end(), f.base.begin(), f.base.end());
    double lo[3] = {1e30, 1e30, 1e30}, hi[3] = {-1e30, -1e30, -1e30};
    for (size_t i = 0; i < all.size(); ++i) {
      lo[i % 3] = std::min(lo[i % 3], double(all[i]));
      hi[i % 3] = std::max(hi[i % 3], double(all[i]));
    }
    const double diag = std::sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                                  (hi[2] - lo[2]) * (hi[2] - lo[2]));
    for (double share : {1e-3, 1e-4}) {
      TempDir dir;
      gltf::FileOptions o;
      o.max_error = share * diag;
      gltf::EncodeReport report;
      Status st = test::encode_file(sample(name), dir.file("out.glb"), o, &report);
      ASSERT_TRUE(st.ok) << st.message;
      gltf::Document out;
      ASSERT_TRUE(gltf::load_document(dir.file("out.glb"), &out).ok);
      gltf::Comparison c;
      ASSERT_TRUE(gltf::compare_documents(orig, out, &c).ok);
      ASSERT_FALSE(c.per_primitive.empty());
      for (const auto& p : c.per_primitive) {
        EXPECT_LE(p.base_max_error, o.max_error) << name;
        for (const auto& t : p.targets) EXPECT_LE(t.max_frame, o.max_error * 1.0001) << name << " " << t.name;
      }
      for (const auto& p : report.primitives)
        for (double e : p.target_error) EXPECT_LE(e, o.max_error) << name;
    }
  }
}

// Frame sequences are told from blendshapes by their clips.
TEST(Blendshapes, KindFromClips) {
  gltf::Document tube, face;
  ASSERT_TRUE(gltf::load_document(sample("bending-tube.glb"), &tube).ok);
  ASSERT_TRUE(gltf::load_document(sample("skinned-face.glb"), &face).ok);
  EXPECT_EQ(gltf::morph_kind(tube, 0), gltf::MorphKind::kFrameSequence);
  EXPECT_EQ(gltf::morph_kind(face, 0), gltf::MorphKind::kBlendshapes);
  tube.json.erase("animations");  // driven by code: every target on its own
  EXPECT_EQ(gltf::morph_kind(tube, 0), gltf::MorphKind::kBlendshapes);
  for (const char* name : {"flamingo.glb", "horse.glb", "robot-expressive.glb", "avatar-visemes.glb"}) {
    gltf::Document d;
    if (!test::file_exists(realworld(name))) continue;
    ASSERT_TRUE(gltf::load_document(realworld(name), &d).ok);
    int mesh = std::string(name) == "robot-expressive.glb" ? 2 : 0;
    // flamingo cross-fades consecutive frames; robot's tracks are constant.
    bool frames = std::string(name) == "flamingo.glb" || std::string(name) == "horse.glb";
    EXPECT_EQ(gltf::morph_kind(d, mesh), frames ? gltf::MorphKind::kFrameSequence : gltf::MorphKind::kBlendshapes)
        << name;
  }
}

// One stream per target decodes to what the encoder reported, and the
// automatic choice is never larger than either representation.
TEST(Blendshapes, PerTargetStreamsAndTheChoice) {
  TempDir dir;
  uint64_t bytes[3];
  const gltf::Representation reps[3] = {gltf::Representation::kPca, gltf::Representation::kPerTarget,
                                        gltf::Representation::kAuto};
  gltf::Document orig;
  ASSERT_TRUE(gltf::load_document(sample("skinned-face.glb"), &orig).ok);
  for (int i = 0; i < 3; ++i) {
    gltf::FileOptions o;
    o.representation = reps[i];
    gltf::EncodeReport report;
    ASSERT_TRUE(test::encode_file(sample("skinned-face.glb"), dir.file("out.glb"), o, &report).ok);
    bytes[i] = 0;
    for (const auto& p : report.primitives) {
      bytes[i] += p.stats.stream_bytes;
      if (p.target_extent.empty()) continue;
      if (i == 1) {
        EXPECT_EQ(p.representation, "per-target");
        EXPECT_EQ(p.stats.chunks, p.stats.target_count);
      }
    }
    gltf::Document out;
    ASSERT_TRUE(gltf::load_document(dir.file("out.glb"), &out).ok);
    gltf::Comparison c;
    ASSERT_TRUE(gltf::compare_documents(orig, out, &c).ok);
    for (const auto& p : c.per_primitive)
      for (const auto& t : p.targets)
        if (t.max_displacement > 0) {
          EXPECT_LE(t.max_relative(), 0.01) << i << " " << t.name;
        }
  }
  EXPECT_LE(bytes[2], std::min(bytes[0], bytes[1]));
}

// Blendshapes decode to exact zeros where a target does not move, so the
// plain targets of --fallback and of dmc decode are stored sparse: the
// skinned sample's input is 259 KB, dense fallback targets alone would be
// 7 x 1190 x 12 bytes.
TEST(Blendshapes, ZeroRegionsStaySparse) {
  TempDir dir;
  gltf::FileOptions o;
  o.fallback = true;
  gltf::EncodeReport report;
  ASSERT_TRUE(test::encode_file(sample("skinned-face.glb"), dir.file("fb.glb"), o, &report).ok);
  ASSERT_TRUE(test::encode_file(sample("skinned-face.glb"), dir.file("c.glb"), gltf::FileOptions(), &report).ok);
  gltf::Document fb, dec;
  ASSERT_TRUE(gltf::load_document(dir.file("fb.glb"), &fb).ok);
  ASSERT_TRUE(gltf::load_document(dir.file("c.glb"), &dec).ok);
  std::vector<gltf::MorphFrames> streamed;
  ASSERT_TRUE(gltf::extract_frames(dec, &streamed).ok);  // what the plugin decodes
  ASSERT_TRUE(gltf::decode_document(&dec).ok);
  for (gltf::Document* d : {&fb, &dec}) {
    size_t sparse = 0, targets = 0, moved = 0, vertices = 0;
    for (const Json& mesh : d->json["meshes"])
      for (const Json& prim : mesh["primitives"])
        for (const Json& t : gltf::member(prim, "targets")) {
          const Json& a = d->json["accessors"][t["POSITION"].get<size_t>()];
          ++targets;
          vertices += a["count"].get<size_t>();
          if (a.contains("sparse")) {
            ++sparse;
            moved += a["sparse"]["count"].get<size_t>();
          } else if (!a.contains("bufferView")) {
            ++sparse;  // no vertex moves
          } else {
            moved += a["count"].get<size_t>();
          }
        }
    EXPECT_EQ(targets, 14u);
    EXPECT_GE(sparse, 12u);
    EXPECT_LT(moved * 3, vertices);
    // The sparse data is exactly what the streams decode to.
    for (size_t p = 0; p < streamed.size(); ++p) {
      const Json& prim = d->json["meshes"][size_t(streamed[p].mesh)]["primitives"][size_t(streamed[p].primitive)];
      std::vector<float> plain;
      bool present = false;
      ASSERT_TRUE(gltf::read_target_attribute(*d, prim, "POSITION", streamed[p].vertex_count, &plain, &present).ok);
      EXPECT_EQ(plain, streamed[p].targets);
    }
  }
}

// A .gltf's input size is every file it is made of.
TEST(WholeFile, GltfSizeCountsExternalFiles) {
  TempDir dir;
  gltf::Document glb;
  ASSERT_TRUE(gltf::load_document(sample("bending-tube.glb"), &glb).ok);
  ASSERT_EQ(glb.buffers.size(), 1u);
  Json j = glb.json;
  j["buffers"][0]["uri"] = "tube.bin";
  {
    std::ofstream(dir.file("tube.gltf")) << j.dump();
    std::ofstream bin(dir.file("tube.bin"), std::ios::binary);
    bin.write(reinterpret_cast<const char*>(glb.buffers[0].data()), std::streamsize(glb.buffers[0].size()));
  }
  gltf::Document d;
  ASSERT_TRUE(gltf::load_document(dir.file("tube.gltf"), &d).ok);
  EXPECT_EQ(d.file_bytes, fs::file_size(dir.file("tube.gltf")) + fs::file_size(dir.file("tube.bin")));
  const std::string stress = realworld("MorphStressTest/MorphStressTest.gltf");
  if (test::file_exists(stress)) {
    ASSERT_TRUE(gltf::load_document(stress, &d).ok);
    uint64_t total = 0;
    for (const auto& e : fs::directory_iterator(fs::path(stress).parent_path()))
      if (e.path().extension() != ".md") total += fs::file_size(e.path());
    EXPECT_EQ(d.file_bytes, total);
  }
}

// Sampler values at every input key time, |components| per key.
std::vector<float> sampled(const gltf::Document& d, const Json& sampler, int components, size_t keys) {
  std::vector<float> out;
  EXPECT_TRUE(gltf::read_floats(d, sampler["output"].get<int>(), components, &out).ok);
  const size_t per_key = out.size() / std::max<size_t>(1, d.json["accessors"][sampler["input"].get<size_t>()]["count"].get<size_t>());
  std::vector<float> all;
  for (size_t k = 0; k < keys; ++k)  // a one-key track holds at every time
    for (size_t i = 0; i < per_key; ++i) all.push_back(out[(out.size() == per_key ? 0 : k * per_key) + i]);
  return all;
}

// Animation data is made smaller within stated precision: rotations and
// weights within 2^-12 of full scale, other values within 2^-16 of
// themselves, every key time kept, constant tracks reduced to one key.
TEST(WholeFile, AnimationsCompactedWithinTheirPrecision) {
  for (const std::string& in : {sample("skinned-face.glb"), realworld("robot-expressive.glb")}) {
    if (!test::file_exists(in)) {
      std::printf("%s not present; skipping it\n", in.c_str());
      continue;
    }
    TempDir dir;
    gltf::EncodeReport report;
    ASSERT_TRUE(test::encode_file(in, dir.file("out.glb"), gltf::FileOptions(), &report).ok);
    gltf::Document orig, out;
    ASSERT_TRUE(gltf::load_document(in, &orig).ok);
    ASSERT_TRUE(gltf::load_document(dir.file("out.glb"), &out).ok);
    ASSERT_EQ(orig.json["animations"].size(), out.json["animations"].size());
    size_t tracks = 0, one_key = 0;
    for (size_t a = 0; a < orig.json["animations"].size(); ++a)
      for (const Json& ch : orig.json["animations"][a]["channels"]) {
        const std::string path = ch["target"]["path"];
        const int comps = path == "rotation" ? 4 : path == "weights" ? 1 : 3;
        const Json& so = orig.json["animations"][a]["samplers"][ch["sampler"].get<size_t>()];
        const Json& sc = out.json["animations"][a]["samplers"][ch["sampler"].get<size_t>()];
        std::vector<float> times;
        ASSERT_TRUE(gltf::read_floats(orig, so["input"].get<int>(), 1, &times).ok);
        std::vector<float> want = sampled(orig, so, comps, times.size()), got = sampled(out, sc, comps, times.size());
        ASSERT_EQ(want.size(), got.size()) << in << " " << path;
        for (size_t i = 0; i < want.size(); ++i) {
          double tol = path == "rotation" || path == "weights" ? 1.0 / 4096 : std::ldexp(std::fabs(want[i]), -16);
          ASSERT_LE(std::fabs(double(want[i]) - got[i]), tol + 1e-7) << in << " " << path << " value " << i;
        }
        size_t keys = out.json["accessors"][sc["input"].get<size_t>()]["count"].get<size_t>();
        EXPECT_TRUE(keys == times.size() || keys == 1);
        one_key += keys == 1 && times.size() > 1;
        ++tracks;
      }
    EXPECT_GT(tracks, 0u) << in;
    if (in.find("robot") != std::string::npos) {
      EXPECT_GT(one_key, 0u);
    }
  }
}

std::string gltfpack() {
  std::string p = std::string(DMC_SAMPLES_DIR) + "/../viewer-sample/node_modules/.bin/gltfpack";
  return test::file_exists(p) ? p : std::string();
}

// gltfpack output run through dmc comes out smaller than it went in, and
// what dmc does not recompress (target-less geometry, animations) keeps its
// meshopt compression.
TEST(WholeFile, GltfpackOutputShrinksAndStaysCompressed) {
  const std::string gp = gltfpack();
  if (gp.empty()) GTEST_SKIP() << "gltfpack not installed (npm ci in viewer-sample/); skipping";
  std::vector<std::string> inputs = {sample("skinned-face.glb")};
  if (test::file_exists(realworld("avatar-visemes.glb"))) inputs.push_back(realworld("avatar-visemes.glb"));
  for (const std::string& in : inputs) {
    TempDir dir;
    for (const char* args : {"-cc -af 0 -vp 14 -kn", ""}) {
      std::string cmd = gp + " -i '" + in + "' -o '" + dir.file("gp.glb") + "' " + args + " > /dev/null 2>&1";
      ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
      gltf::EncodeReport report;
      Status st = test::encode_file(dir.file("gp.glb"), dir.file("out.glb"), gltf::FileOptions(), &report);
      ASSERT_TRUE(st.ok) << st.message;
      const uint64_t before = fs::file_size(dir.file("gp.glb")), after = fs::file_size(dir.file("out.glb"));
      EXPECT_LT(after, before) << in << " gltfpack " << args;
      gltf::Document out, packed;
      ASSERT_TRUE(gltf::load_document(dir.file("out.glb"), &out).ok);
      ASSERT_TRUE(gltf::load_document(dir.file("gp.glb"), &packed).ok);
      auto meshopt_views = [](const gltf::Document& d) {
        for (const Json& v : d.json["bufferViews"])
          if (gltf::is_meshopt_view(v)) return true;
        return false;
      };
      // gltfpack compresses with -cc (its default only quantises).
      EXPECT_EQ(meshopt_views(out), meshopt_views(packed)) << in << " gltfpack " << args;
      EXPECT_EQ(meshopt_views(packed), std::string(args).find("-cc") != std::string::npos);
      gltf::Document orig;
      ASSERT_TRUE(gltf::load_document(in, &orig).ok);
      gltf::Comparison c;
      ASSERT_TRUE(gltf::compare_documents(orig, out, &c).ok) << in << " gltfpack " << args;
    }
  }
}

}  // namespace
}  // namespace dmc

namespace dmc {
namespace {

// One dmc bench run times a released 1.0 file and a file of today's
// encoder (2.0) side by side, and says which bitstream each is.
TEST(Cli, BenchTimesSeveralFilesAndNamesTheirBitstream) {
  test::TempDir tmp;
  const std::string v1 = std::string(DMC_SAMPLES_DIR) + "/../tests/golden/v1.0/wave-sheet-default.glb";
  const std::string v2 = tmp.file("v2.glb");
  ASSERT_EQ(test::run("encode " + std::string(DMC_SAMPLES_DIR) + "/wave-sheet.glb -o " + v2 + " -q"), 0);
  std::string out;
  ASSERT_EQ(test::run("bench " + v1 + " " + v2 + " --runs 3 --json", &out), 0);
  const gltf::Json j = gltf::Json::parse(out, nullptr, false);
  ASSERT_TRUE(j.is_object()) << out;
  ASSERT_EQ(j["files"].size(), 2u);
  EXPECT_EQ(j["files"][0]["bitstream"], "1.0");
  EXPECT_EQ(j["files"][1]["bitstream"], "2.0");
  EXPECT_EQ(j["files"][0]["output_bytes"], j["files"][1]["output_bytes"]);
  EXPECT_GT(j["files"][1]["decode_ms"].get<double>(), 0.0);
  EXPECT_NE(test::run("bench " + v1 + " " + tmp.file("missing.glb")), 0);
}

}  // namespace
}  // namespace dmc
