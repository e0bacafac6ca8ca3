// The glTF side and the command line: extension layout, what survives,
// decode back to plain glTF, exit codes and no partial outputs.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "dmc/dmc_decode.h"
#include "draco/compression/decode.h"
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

std::string sample(const char* name) { return std::string(DMC_SAMPLES_DIR) + "/" + name; }

using test::TempDir;

using test::run;

TEST(Gltf, EncodedFileLayout) {
  gltf::Document doc;
  ASSERT_TRUE(gltf::load_document(sample("blob-moon.glb"), &doc).ok);
  Json original = doc.json;
  gltf::FileOptions o;
  o.codec.error_pct = 0.05;
  gltf::EncodeReport report;
  ASSERT_TRUE(gltf::encode_document(&doc, o, &report).ok);
  ASSERT_EQ(report.primitives.size(), 1u);
  TempDir dir;
  ASSERT_TRUE(gltf::save_document(doc, dir.file("out.glb")).ok);

  gltf::Document back;
  ASSERT_TRUE(gltf::load_document(dir.file("out.glb"), &back).ok);
  const Json& j = back.json;
  EXPECT_EQ(j["extensionsUsed"], Json::array({gltf::kExtension, gltf::kDraco}));
  EXPECT_EQ(j["extensionsRequired"], Json::array({gltf::kExtension, gltf::kDraco}));
  const Json& prim = j["meshes"][0]["primitives"][0];
  ASSERT_TRUE(prim["extensions"][gltf::kExtension]["bufferView"].is_number_integer());
  for (const Json& t : prim["targets"]) {
    const Json& a = j["accessors"][t["POSITION"].get<size_t>()];
    EXPECT_FALSE(a.contains("bufferView"));
    EXPECT_EQ(a["count"], original["accessors"][0]["count"]);
    EXPECT_EQ(a["type"], "VEC3");
    EXPECT_EQ(a["componentType"], 5126);
    EXPECT_EQ(a["min"].size(), 3u);
    EXPECT_EQ(a["max"].size(), 3u);
  }
  // Everything dmc does not compress is as it was; accessors are renumbered,
  // so animations are compared by their data.
  for (const char* key : {"asset", "scene", "scenes", "nodes"}) EXPECT_EQ(j[key], original[key]) << key;
  gltf::Document orig_doc;
  ASSERT_TRUE(gltf::load_document(sample("blob-moon.glb"), &orig_doc).ok);
  ASSERT_EQ(j["animations"].size(), original["animations"].size());
  for (size_t a = 0; a < j["animations"].size(); ++a) {
    EXPECT_EQ(j["animations"][a]["channels"], original["animations"][a]["channels"]);
    for (size_t s = 0; s < j["animations"][a]["samplers"].size(); ++s) {
      const Json& sn = j["animations"][a]["samplers"][s];
      const Json& so = original["animations"][a]["samplers"][s];
      EXPECT_EQ(sn["interpolation"], so["interpolation"]);
      for (const char* k : {"input", "output"}) {
        std::vector<float> vn, vo;
        ASSERT_TRUE(gltf::read_floats(back, sn[k].get<int>(), 1, &vn).ok);
        ASSERT_TRUE(gltf::read_floats(orig_doc, so[k].get<int>(), 1, &vo).ok);
        EXPECT_EQ(vn, vo) << k;
      }
    }
  }
  // The one-hot weight track is stored sparsely.
  EXPECT_TRUE(j["accessors"][j["animations"][0]["samplers"][0]["output"].get<size_t>()].contains("sparse"));
  EXPECT_EQ(j["meshes"][0]["extras"], original["meshes"][0]["extras"]);
  EXPECT_EQ(j["meshes"][0]["weights"], original["meshes"][0]["weights"]);
  EXPECT_EQ(prim["attributes"], original["meshes"][0]["primitives"][0]["attributes"]);
  const Json& draco = prim["extensions"][gltf::kDraco];
  EXPECT_TRUE(draco["bufferView"].is_number_integer());
  EXPECT_TRUE(draco["attributes"].contains("POSITION"));
  EXPECT_FALSE(j["accessors"][prim["attributes"]["POSITION"].get<size_t>()].contains("bufferView"));
  EXPECT_FALSE(j["accessors"][prim["indices"].get<size_t>()].contains("bufferView"));

  std::vector<gltf::MorphFrames> fo, fc;
  ASSERT_TRUE(gltf::extract_frames(orig_doc, &fo).ok);
  ASSERT_TRUE(gltf::extract_frames(back, &fc).ok);
  gltf::Comparison c;
  ASSERT_TRUE(gltf::compare_frames(fo, fc, &c).ok);
  EXPECT_LE(c.error.kg_pct(), 0.05);
  EXPECT_NEAR(c.error.kg_pct(), report.primitives[0].stats.kg_error_pct, 1e-4);
}

// The dmc stream follows the vertices and triangles a Draco decoder makes of
// the file, not the encoder's input: decode the Draco buffer with Draco
// alone, the stream with the C API alone, add them up and compare with the
// original frames. Draco reorders the vertices, so the match is by trajectory.
TEST(Gltf, DracoBaseDecodedIndependently) {
  for (const char* name : {"blob-moon.glb", "wave-sheet.glb", "bending-tube.glb"}) {
    SCOPED_TRACE(name);
    gltf::Document orig;
    ASSERT_TRUE(gltf::load_document(sample(name), &orig).ok);
    gltf::Document doc = orig;
    gltf::FileOptions o;
    o.codec.error_pct = 0.05;
    gltf::EncodeReport report;
    ASSERT_TRUE(gltf::encode_document(&doc, o, &report).ok);
    std::vector<uint8_t> bytes;
    ASSERT_TRUE(gltf::serialise_document(doc, true, &bytes).ok);
    gltf::Document back;
    ASSERT_TRUE(gltf::parse_document(bytes, "", &back).ok);
    const Json& prim = back.json["meshes"][0]["primitives"][0];
    const Json& dext = prim["extensions"][gltf::kDraco];
    const Json& mext = prim["extensions"][gltf::kExtension];
    ASSERT_TRUE(mext["bufferView"].is_number_integer()) << "one chunk expected";

    const uint8_t* data;
    size_t size;
    ASSERT_TRUE(gltf::buffer_view_bytes(back, dext["bufferView"].get<int>(), &data, &size).ok);
    draco::DecoderBuffer buf;
    buf.Init(reinterpret_cast<const char*>(data), size);
    draco::Decoder decoder;
    auto decoded = decoder.DecodeMeshFromBuffer(&buf);
    ASSERT_TRUE(decoded.ok()) << decoded.status().error_msg();
    const draco::Mesh& mesh = *decoded.value();
    const draco::PointAttribute* pos = mesh.GetAttributeByUniqueId(dext["attributes"]["POSITION"].get<uint32_t>());
    ASSERT_NE(pos, nullptr);
    gltf::MorphFrames cand;
    cand.vertex_count = mesh.num_points();
    cand.base.resize(size_t(cand.vertex_count) * 3);
    for (uint32_t v = 0; v < cand.vertex_count; ++v)
      ASSERT_TRUE((pos->ConvertValue<float, 3>(pos->mapped_index(draco::PointIndex(v)), &cand.base[v * 3])));
    for (draco::FaceIndex f(0); f < mesh.num_faces(); ++f)
      for (int c = 0; c < 3; ++c) cand.triangles.push_back(mesh.face(f)[c].value());

    ASSERT_TRUE(gltf::buffer_view_bytes(back, mext["bufferView"].get<int>(), &data, &size).ok);
    dmc_info info;
    const char* msg = nullptr;
    ASSERT_EQ(dmc_read_info(data, size, nullptr, &info, &msg), DMC_OK) << msg;
    ASSERT_EQ(info.vertex_count, cand.vertex_count);
    cand.target_count = info.target_count;
    cand.targets.resize(info.output_floats);
    dmc_decode_params p = {};
    p.indices = cand.triangles.data();
    p.index_count = cand.triangles.size();
    p.base_positions = cand.base.data();
    p.targets = cand.targets.data();
    p.target_floats = info.output_floats;
    ASSERT_EQ(dmc_decode(data, size, &p), DMC_OK) << p.error_detail;

    std::vector<gltf::MorphFrames> fo;
    ASSERT_TRUE(gltf::extract_frames(orig, &fo).ok);
    ASSERT_EQ(fo.size(), 1u);
    std::copy(fo[0].transform, fo[0].transform + 16, cand.transform);
    gltf::Comparison c;
    ASSERT_TRUE(gltf::compare_frames(fo, {cand}, &c).ok);
    EXPECT_LE(c.error.kg_pct(), 0.05);
    EXPECT_NEAR(c.error.kg_pct(), report.primitives[0].stats.kg_error_pct, 1e-4);
  }
}

// Compaction keeps every byte still referred to and drops the rest.
TEST(Gltf, CompactBuffersKeepsReferencedBytes) {
  gltf::Document doc;
  ASSERT_TRUE(gltf::load_document(sample("wave-sheet.glb"), &doc).ok);
  std::vector<uint8_t> before, after;
  ASSERT_TRUE(gltf::serialise_document(doc, true, &before).ok);
  ASSERT_TRUE(gltf::compact_buffers(&doc).ok);
  ASSERT_TRUE(gltf::serialise_document(doc, true, &after).ok);
  EXPECT_EQ(before, after);
  // Unreference the first target's data: the buffer shrinks by its bytes.
  Json& prim = doc.json["meshes"][0]["primitives"][0];
  size_t size = doc.buffers[0].size();
  Json& acc = doc.json["accessors"][prim["targets"][0]["POSITION"].get<size_t>()];
  size_t freed = doc.json["bufferViews"][acc["bufferView"].get<size_t>()]["byteLength"].get<size_t>();
  acc.erase("bufferView");
  ASSERT_TRUE(gltf::compact_buffers(&doc).ok);
  EXPECT_LE(doc.buffers[0].size(), size - freed + 3);
  EXPECT_EQ(&prim, &doc.json["meshes"][0]["primitives"][0]);  // references stay valid
}

TEST(Gltf, LongAnimationsAreChunked) {
  gltf::Document doc;
  ASSERT_TRUE(gltf::load_document(sample("wave-sheet.glb"), &doc).ok);  // 48 frames
  gltf::FileOptions o;
  o.codec.error_pct = 0.05;
  o.max_chunk_frames = 20;  // chunks of at most 19 targets: 3 streams
  gltf::EncodeReport report;
  ASSERT_TRUE(gltf::encode_document(&doc, o, &report).ok);
  EXPECT_EQ(report.primitives[0].stats.chunks, 3u);
  TempDir dir;
  ASSERT_TRUE(gltf::save_document(doc, dir.file("c.glb")).ok);
  gltf::Document back, orig;
  ASSERT_TRUE(gltf::load_document(dir.file("c.glb"), &back).ok);
  ASSERT_TRUE(gltf::load_document(sample("wave-sheet.glb"), &orig).ok);
  const Json& ext = back.json["meshes"][0]["primitives"][0]["extensions"][gltf::kExtension];
  EXPECT_EQ(ext["chunks"].size(), 2u);
  std::vector<gltf::MorphFrames> fo, fc;
  ASSERT_TRUE(gltf::extract_frames(orig, &fo).ok);
  ASSERT_TRUE(gltf::extract_frames(back, &fc).ok);
  gltf::Comparison c;
  ASSERT_TRUE(gltf::compare_frames(fo, fc, &c).ok);
  EXPECT_LE(c.error.kg_pct(), 0.05);  // the whole animation, not each chunk, meets the target
  EXPECT_NEAR(c.error.kg_pct(), report.primitives[0].stats.kg_error_pct, 1e-4);
  ASSERT_TRUE(gltf::decode_document(&back).ok);
  std::vector<gltf::MorphFrames> fd;
  ASSERT_TRUE(gltf::extract_frames(back, &fd).ok);
  EXPECT_EQ(fd[0].targets, fc[0].targets);  // decode is seamless across chunks
}

TEST(Gltf, RawBaseKeepsAccessors) {
  gltf::Document doc;
  ASSERT_TRUE(gltf::load_document(sample("wave-sheet.glb"), &doc).ok);
  Json original = doc.json;
  gltf::FileOptions o;
  o.base = gltf::BaseMode::kRaw;
  gltf::EncodeReport report;
  ASSERT_TRUE(gltf::encode_document(&doc, o, &report).ok);
  const Json& prim = doc.json["meshes"][0]["primitives"][0];
  EXPECT_FALSE(prim["extensions"].contains(gltf::kDraco));
  EXPECT_EQ(doc.json["extensionsRequired"], Json::array({gltf::kExtension}));
  EXPECT_EQ(doc.json["accessors"][0], original["accessors"][0]);  // the base POSITION, untouched
}

TEST(Gltf, DecodeGivesPlainFile) {
  TempDir dir;
  ASSERT_EQ(run("encode " + sample("wave-sheet.glb") + " -o " + dir.file("c.glb") + " --error 0.1 -q"), 0);
  ASSERT_EQ(run("decode " + dir.file("c.glb") + " -o " + dir.file("d.glb")), 0);
  gltf::Document d;
  ASSERT_TRUE(gltf::load_document(dir.file("d.glb"), &d).ok);
  EXPECT_FALSE(d.json.contains("extensionsUsed"));
  EXPECT_FALSE(d.json.contains("extensionsRequired"));
  for (const Json& t : d.json["meshes"][0]["primitives"][0]["targets"])
    EXPECT_TRUE(d.json["accessors"][t["POSITION"].get<size_t>()].contains("bufferView"));
  // The compressed and the decoded file show the same frames, bit for bit.
  gltf::Document c;
  ASSERT_TRUE(gltf::load_document(dir.file("c.glb"), &c).ok);
  std::vector<gltf::MorphFrames> fc, fd;
  ASSERT_TRUE(gltf::extract_frames(c, &fc).ok);
  ASSERT_TRUE(gltf::extract_frames(d, &fd).ok);
  EXPECT_EQ(fc[0].targets, fd[0].targets);
  EXPECT_EQ(fc[0].base, fd[0].base);
  EXPECT_EQ(fc[0].triangles, fd[0].triangles);
  // Decoding to .gltf (embedded buffer) works as well.
  ASSERT_EQ(run("decode " + dir.file("c.glb") + " -o " + dir.file("d.gltf")), 0);
  gltf::Document g;
  ASSERT_TRUE(gltf::load_document(dir.file("d.gltf"), &g).ok);
}

TEST(Cli, CompareAndInfoJson) {
  TempDir dir;
  ASSERT_EQ(run("encode " + sample("bending-tube.glb") + " -o " + dir.file("c.glb") + " --error 0.08 -q"), 0);
  std::string out;
  ASSERT_EQ(run("compare " + sample("bending-tube.glb") + " " + dir.file("c.glb") + " --json", &out), 0);
  Json j = Json::parse(out);
  for (const char* key : {"vertices", "frames", "bytes", "bpfv", "kg_error_pct", "max_error"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_LE(j["kg_error_pct"].get<double>(), 0.08);
  EXPECT_EQ(j["bytes"].get<uint64_t>(), fs::file_size(dir.file("c.glb")));
  EXPECT_NEAR(j["bpfv"].get<double>(), 8.0 * j["bytes"].get<double>() / (j["vertices"].get<double>() * j["frames"].get<double>()), 1e-9);
  ASSERT_EQ(run("info " + dir.file("c.glb") + " --json", &out), 0);
  Json i = Json::parse(out);
  const Json& p = i["primitives"][0];
  for (const char* key : {"mesh", "primitive", "vertices", "frames", "basis_size", "quant_bits", "strategy", "cost"})
    EXPECT_TRUE(p.contains(key)) << key;
  for (const char* key : {"header", "average", "basis", "flags", "residuals"})
    EXPECT_TRUE(p["section_bytes"].contains(key)) << key;
  EXPECT_EQ(p["strategy"], "s2");
  EXPECT_EQ(p["cost"], "entropy");
  // Where the file's bytes go adds up to the file.
  const Json& parts = i["file_sections"];
  EXPECT_GT(parts["draco"].get<uint64_t>(), 0u);
  EXPECT_EQ(parts["dmc"].get<uint64_t>(), p["stream_bytes"].get<uint64_t>());
  uint64_t sections = 0;
  for (const Json& v : parts["dmc_sections"]) sections += v.get<uint64_t>();
  EXPECT_EQ(sections, parts["dmc"].get<uint64_t>());
  EXPECT_EQ(parts["json"].get<uint64_t>() + parts["draco"].get<uint64_t>() + parts["dmc"].get<uint64_t>() +
                parts["other"].get<uint64_t>(),
            i["file_bytes"].get<uint64_t>());
  // A plain candidate is compared too; against itself the error is zero.
  ASSERT_EQ(run("compare " + sample("bending-tube.glb") + " " + sample("bending-tube.glb") + " --json", &out), 0);
  EXPECT_EQ(Json::parse(out)["kg_error_pct"].get<double>(), 0.0);
}

TEST(Cli, FixedParametersAndStrategies) {
  TempDir dir;
  std::string out;
  ASSERT_EQ(run("encode " + sample("blob-moon.glb") + " -o " + dir.file("c.glb") +
                " --bits 5 --basis 9 --strategy s3 --cost length -q"), 0);
  ASSERT_EQ(run("info " + dir.file("c.glb") + " --json", &out), 0);
  const Json p = Json::parse(out)["primitives"][0];
  EXPECT_EQ(p["basis_size"], 9);
  EXPECT_EQ(p["quant_bits"], 5.0);
  EXPECT_EQ(p["strategy"], "s3");
  EXPECT_EQ(p["cost"], "length");
}

TEST(Cli, SeveralInputsConvertInParallel) {
  TempDir dir;
  {
    std::FILE* f = std::fopen(dir.file("broken.glb").c_str(), "wb");
    std::fputs("glTF?", f);
    std::fclose(f);
  }
  fs::create_directory(dir.path / "out");
  std::string out;
  int rc = run("encode " + sample("wave-sheet.glb") + " " + dir.file("broken.glb") + " " + sample("blob-moon.glb") +
                   " --out-dir " + dir.file("out") + " --error 0.1 --json",
               &out);
  EXPECT_EQ(rc, 1);  // one input failed...
  Json j = Json::parse(out);
  ASSERT_EQ(j.size(), 3u);
  EXPECT_TRUE(j[1].contains("error"));
  EXPECT_TRUE(fs::exists(dir.path / "out" / "wave-sheet.glb"));  // ...the others were converted
  EXPECT_TRUE(fs::exists(dir.path / "out" / "blob-moon.glb"));
  EXPECT_FALSE(fs::exists(dir.path / "out" / "broken.glb"));
  EXPECT_EQ(size_t(std::distance(fs::directory_iterator(dir.path / "out"), fs::directory_iterator())), 2u);
  EXPECT_EQ(run("encode " + sample("wave-sheet.glb") + " " + sample("blob-moon.glb") + " -o " + dir.file("x.glb")), 2);
}

TEST(Cli, FailuresExitNonZeroAndLeaveNothing) {
  TempDir dir;
  std::string out = dir.file("out.glb");
  // Usage errors.
  EXPECT_EQ(run("encode"), 2);
  EXPECT_EQ(run("encode " + sample("blob-moon.glb") + " -o " + out + " --bits 4"), 2);
  EXPECT_EQ(run("encode " + sample("blob-moon.glb") + " -o " + out + " --strategy s9"), 2);
  EXPECT_EQ(run("frobnicate"), 2);
  // Bad inputs.
  {
    std::FILE* f = std::fopen(dir.file("junk.glb").c_str(), "wb");
    std::fputs("glTF this is not a real file", f);
    std::fclose(f);
  }
  EXPECT_EQ(run("encode " + dir.file("junk.glb") + " -o " + out), 1);
  std::vector<uint8_t> bytes = test::read_bytes(sample("blob-moon.glb"));
  {
    std::FILE* f = std::fopen(dir.file("cut.glb").c_str(), "wb");
    std::fwrite(bytes.data(), 1, bytes.size() / 2, f);
    std::fclose(f);
  }
  EXPECT_EQ(run("encode " + dir.file("cut.glb") + " -o " + out), 1);
  EXPECT_EQ(run("decode " + dir.file("cut.glb") + " -o " + out), 1);
  EXPECT_EQ(run("info " + dir.file("cut.glb")), 1);
  EXPECT_EQ(run("encode " + sample("blob-moon.glb") + " -o /nonexistent-dir/out.glb"), 1);
  EXPECT_EQ(run("encode " + sample("blob-moon.glb") + " -o " + out + " --error 0"), 1);
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(dir.entries(), 2u);  // junk.glb and cut.glb only: no temporaries left
}

}  // namespace
}  // namespace dmc
