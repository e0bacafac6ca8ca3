// Golden files: compressed files of each released bitstream version, kept
// forever. Every decoder must decode every stream in them to exactly the
// float32 targets recorded in the manifest (SHA-256 of the T x V x 3 output
// as little-endian bytes). tests/golden/make_golden.py wrote them; never
// regenerate a released version's files, add a new version directory.
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "dmc/dmc_decode.h"
#include "gltf/accessor.h"
#include "gltf/base_mesh.h"
#include "gltf/document.h"
#include "gltf/morph_file.h"
#include "sha256.h"

namespace dmc {
namespace {

using gltf::Json;

const char* kVersions[] = {"v1.0", "v2.0"};

std::string dir_of(const char* version) { return std::string(DMC_TESTS_DIR) + "/golden/" + version; }

std::vector<uint8_t> read_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::vector<uint8_t>((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

Json manifest(const char* version) {
  std::vector<uint8_t> b = read_file(dir_of(version) + "/manifest.json");
  Json j = Json::parse(b.begin(), b.end(), nullptr, false);
  EXPECT_FALSE(j.is_discarded()) << version;
  return j;
}

std::string float_sha256(const std::vector<float>& v) {
  std::vector<uint8_t> bytes(v.size() * 4);
  for (size_t i = 0; i < v.size(); ++i) {
    uint32_t bits;
    std::memcpy(&bits, &v[i], 4);
    for (int k = 0; k < 4; ++k) bytes[4 * i + size_t(k)] = uint8_t(bits >> (8 * k));
  }
  return test::sha256(bytes.data(), bytes.size());
}

// A manifest entry's chunk: 1.0 manifests have none (one stream per
// attribute); from 2.0 on every entry names its chunk and first target.
int64_t chunk_of(const Json& s) { return s.value("chunk", int64_t(0)); }
size_t first_target_of(const Json& s) { return s.value("first_target", size_t(0)); }

// The stream of a manifest entry among a document's streams, or nullptr.
const gltf::StreamRef* find_ref(const std::vector<gltf::StreamRef>& refs, const Json& s) {
  for (const auto& r : refs)
    if (r.mesh == s["mesh"] && r.primitive == s["primitive"] && r.semantic == s["semantic"] &&
        int64_t(r.chunk) == chunk_of(s))
      return &r;
  return nullptr;
}

struct GoldenStream {
  std::string label;
  std::vector<uint8_t> bytes;
  Json expect;
};

// Every stream of every golden file, checked against its manifest entry.
std::vector<GoldenStream> golden_streams(const char* version) {
  std::vector<GoldenStream> out;
  Json m = manifest(version);
  for (const Json& f : m["files"]) {
    std::string path = dir_of(version) + "/" + f["file"].get<std::string>();
    std::vector<uint8_t> file = read_file(path);
    EXPECT_EQ(test::sha256(file.data(), file.size()), f["file_sha256"]) << path << " was changed";
    gltf::Document doc;
    Status st = gltf::parse_document(file, dir_of(version), &doc);
    EXPECT_TRUE(st.ok) << path << ": " << st.message;
    if (!st.ok) continue;
    std::vector<gltf::StreamRef> refs;
    EXPECT_TRUE(gltf::find_streams(doc, &refs).ok) << path;
    EXPECT_EQ(refs.size(), f["streams"].size()) << path;
    for (const Json& s : f["streams"]) {
      const gltf::StreamRef* r = find_ref(refs, s);
      EXPECT_NE(r, nullptr) << path << " " << s.dump();
      if (r)
        out.push_back({path + " " + r->semantic + " chunk " + std::to_string(chunk_of(s)),
                       std::vector<uint8_t>(r->data, r->data + r->size), s});
    }
  }
  return out;
}

TEST(Golden, CoverTheFormat) {
  for (const char* version : kVersions) {
    std::set<int> strategies, predictors;
    std::set<std::string> semantics;
    std::set<bool> draco;
    bool zero_basis = false, one_vertex = false, no_triangles = false, chunked = false;
    for (const GoldenStream& g : golden_streams(version)) {
      strategies.insert(g.expect["strategy"].get<int>());
      predictors.insert(g.expect["predictor"].get<int>());
      semantics.insert(g.expect["semantic"].get<std::string>());
      draco.insert(g.expect["draco_base"].get<bool>());
      zero_basis |= g.expect["basis_size"] == 0;
      one_vertex |= g.expect["vertices"] == 1 && g.expect["basis_size"] != 0;
      no_triangles |= g.expect["triangles"] == 0 && g.expect["basis_size"] != 0;
      chunked |= chunk_of(g.expect) > 0;
    }
    EXPECT_EQ(strategies, (std::set<int>{0, 1, 2, 3})) << version;
    EXPECT_EQ(predictors, (std::set<int>{0, 1})) << version;
    EXPECT_TRUE(semantics.count("POSITION") && semantics.count("NORMAL")) << version;
    EXPECT_EQ(draco.size(), 2u) << version;
    if (std::string(version) != "v1.0") {
      // From 2.0 on the synthetic inputs (make_inputs.py) cover these too.
      EXPECT_TRUE(semantics.count("TANGENT")) << version;
      EXPECT_TRUE(zero_basis && one_vertex && no_triangles && chunked) << version;
    }
  }
}

// The stream alone, through the C API, against the base mesh and triangles
// of its primitive (Draco-decoded where the file has Draco).
TEST(Golden, StreamsDecodeToTheRecordedBits) {
  for (const char* version : kVersions) {
    Json m = manifest(version);
    const unsigned major = unsigned(std::stoul(m["bitstream"].get<std::string>()));
    size_t checked = 0;
    for (const Json& f : m["files"]) {
      std::string path = dir_of(version) + "/" + f["file"].get<std::string>();
      gltf::Document doc;
      ASSERT_TRUE(gltf::load_document(path, &doc).ok) << path;
      std::vector<gltf::StreamRef> refs;
      ASSERT_TRUE(gltf::find_streams(doc, &refs).ok) << path;
      for (const Json& s : f["streams"]) {
        const Json& prim = doc.json["meshes"][s["mesh"].get<size_t>()]["primitives"][s["primitive"].get<size_t>()];
        gltf::BaseMesh base;
        ASSERT_TRUE(gltf::read_base_mesh(doc, prim, &base).ok) << path;
        const gltf::StreamRef* ref = find_ref(refs, s);
        ASSERT_NE(ref, nullptr) << path << " " << s.dump();
        const uint8_t* data = ref->data;
        size_t size = ref->size;
        // An exact-size copy, so that AddressSanitizer sees any over-read.
        std::unique_ptr<uint8_t[]> copy(new uint8_t[size]);
        std::memcpy(copy.get(), data, size);
        EXPECT_EQ(test::sha256(copy.get(), size), s["stream_sha256"]) << path;
        dmc_info info;
        ASSERT_EQ(dmc_read_info(copy.get(), size, nullptr, &info, nullptr), DMC_OK) << path;
        EXPECT_EQ(info.bitstream_major, major) << path;
        EXPECT_EQ(info.vertex_count, s["vertices"].get<uint32_t>());
        EXPECT_EQ(info.triangle_count, s["triangles"].get<uint32_t>());
        EXPECT_EQ(info.target_count, s["targets"].get<uint32_t>());
        EXPECT_EQ(info.basis_size, s["basis_size"].get<uint32_t>());
        std::vector<float> positions = base.positions();
        std::vector<float> out(info.output_floats);
        dmc_decode_params p = {};
        p.indices = base.triangles.data();
        p.index_count = base.triangles.size();
        p.base_positions = positions.data();
        p.targets = out.data();
        p.target_floats = out.size();
        ASSERT_EQ(dmc_decode(copy.get(), size, &p), DMC_OK) << path << ": " << p.error_detail;
        EXPECT_EQ(float_sha256(out), s["decoded_sha256"]) << path << " " << s["semantic"];
        ++checked;
      }
    }
    EXPECT_GE(checked, 15u) << version;
  }
}

// The whole file through the converter's decode: the plain targets it
// writes are the recorded bits too.
TEST(Golden, FilesDecodeToTheRecordedBits) {
  for (const char* version : kVersions) {
    Json m = manifest(version);
    for (const Json& f : m["files"]) {
      std::string path = dir_of(version) + "/" + f["file"].get<std::string>();
      gltf::Document doc;
      ASSERT_TRUE(gltf::load_document(path, &doc).ok) << path;
      Status st = gltf::decode_document(&doc);
      ASSERT_TRUE(st.ok) << path << ": " << st.message;
      for (const Json& s : f["streams"]) {
        const Json& prim = doc.json["meshes"][s["mesh"].get<size_t>()]["primitives"][s["primitive"].get<size_t>()];
        std::string sem = s["semantic"];
        // This stream's targets: all of them, or the chunk's.
        const size_t first = first_target_of(s), count = s["targets"].get<size_t>();
        ASSERT_LE(first + count, prim["targets"].size()) << path;
        std::vector<float> all;
        for (size_t t = first; t < first + count; ++t) {
          std::vector<float> one;
          ASSERT_TRUE(gltf::read_floats(doc, prim["targets"][t][sem].get<int>(), 3, &one).ok);
          all.insert(all.end(), one.begin(), one.end());
        }
        EXPECT_EQ(float_sha256(all), s["decoded_sha256"]) << path << " " << sem;
      }
    }
  }
}

// Every proper prefix of every golden stream, each in a fresh buffer of
// exactly its size: rejected as truncated, never read past its end.
TEST(Golden, EveryTruncatedPrefixIsRejected) {
  for (const char* version : kVersions) {
    std::vector<GoldenStream> streams = golden_streams(version);
    ASSERT_FALSE(streams.empty());
    for (const GoldenStream& g : streams) {
      for (size_t n = 0; n < g.bytes.size(); ++n) {
        std::unique_ptr<uint8_t[]> prefix(new uint8_t[n ? n : 1]);
        std::memcpy(prefix.get(), g.bytes.data(), n);
        const uint8_t* data = n ? prefix.get() : nullptr;
        dmc_info info;
        dmc_result r = dmc_read_info(data, n, nullptr, &info, nullptr);
        ASSERT_EQ(r, n ? DMC_ERR_TRUNCATED : DMC_ERR_INVALID_ARGUMENT) << g.label << " prefix " << n;
        float out[3];
        dmc_decode_params p = {};
        p.targets = out;
        p.target_floats = 3;
        ASSERT_EQ(dmc_decode(data, n, &p), r) << g.label << " prefix " << n;
      }
    }
  }
}

}  // namespace
}  // namespace dmc
