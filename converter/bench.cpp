// dmc bench: decoder speed on a file's dmc streams, beside meshopt's
// decoder on a gltfpack file's morph targets, in one process.
#include <meshoptimizer.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "commands.h"
#include "gltf/base_mesh.h"
#include "gltf/document.h"
#include "gltf/morph_file.h"

namespace dmc {
namespace cli {

namespace {

using Json = nlohmann::json;
using Clock = std::chrono::steady_clock;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : (v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]));
}

struct StreamJob {
  const uint8_t* data;
  size_t size;
  std::vector<uint32_t> triangles;
  std::vector<float> base;
  std::vector<float> out;
};

struct MeshoptView {
  const uint8_t* data;
  size_t size, count, stride;
  std::string mode, filter;
  std::vector<uint8_t> out;
};

// The EXT_meshopt_compression views holding morph-target data of a GLB.
bool meshopt_target_views(const std::string& path, std::vector<uint8_t>* file, std::vector<MeshoptView>* views,
                          uint64_t* float_bytes, std::string* error) {
  std::ifstream f(path, std::ios::binary);
  file->assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
  auto le32 = [&](size_t o) {
    return uint32_t((*file)[o]) | (uint32_t((*file)[o + 1]) << 8) | (uint32_t((*file)[o + 2]) << 16) |
           (uint32_t((*file)[o + 3]) << 24);
  };
  if (file->size() < 28 || std::memcmp(file->data(), "glTF", 4) != 0) return *error = "not a GLB", false;
  size_t jl = le32(12);
  if (20 + jl + 8 > file->size()) return *error = "truncated GLB", false;
  Json j = Json::parse(file->begin() + 20, file->begin() + long(20 + jl), nullptr, false);
  if (j.is_discarded()) return *error = "invalid JSON", false;
  size_t bin = 20 + jl + 8, bin_len = le32(20 + jl);
  std::set<int64_t> target_views;
  *float_bytes = 0;
  for (const Json& mesh : gltf::member(j, "meshes"))
    for (const Json& prim : gltf::member(mesh, "primitives"))
      for (const Json& t : gltf::member(prim, "targets"))
        if (t.is_object() && t.contains("POSITION")) {
          const Json& acc = j["accessors"][t["POSITION"].get<size_t>()];
          if (acc.contains("bufferView")) target_views.insert(acc["bufferView"].get<int64_t>());
          *float_bytes += acc.value("count", uint64_t(0)) * 12;
        }
  for (int64_t vi : target_views) {
    const Json& v = j["bufferViews"][size_t(vi)];
    const Json& ext = gltf::member(gltf::member(v, "extensions"), "EXT_meshopt_compression");
    if (!ext.is_object() || ext.empty()) continue;
    MeshoptView mv;
    size_t off = ext.value("byteOffset", size_t(0)), len = ext.value("byteLength", size_t(0));
    if (off + len > bin_len) return *error = "meshopt view outside the binary chunk", false;
    mv.data = file->data() + bin + off;
    mv.size = len;
    mv.count = ext.value("count", size_t(0));
    mv.stride = ext.value("byteStride", size_t(0));
    mv.mode = ext.value("mode", "");
    mv.filter = ext.value("filter", "NONE");
    mv.out.resize(mv.count * mv.stride);
    views->push_back(std::move(mv));
  }
  if (views->empty()) return *error = "no EXT_meshopt_compression target data", false;
  return true;
}

bool decode_meshopt(std::vector<MeshoptView>& views) {
  for (MeshoptView& v : views) {
    if (v.mode != "ATTRIBUTES") return false;
    if (meshopt_decodeVertexBuffer(v.out.data(), v.count, v.stride, v.data, v.size) != 0) return false;
    if (v.filter == "EXPONENTIAL") meshopt_decodeFilterExp(v.out.data(), v.count, v.stride);
    else if (v.filter == "OCTAHEDRAL") meshopt_decodeFilterOct(v.out.data(), v.count, v.stride);
    else if (v.filter == "QUATERNION") meshopt_decodeFilterQuat(v.out.data(), v.count, v.stride);
  }
  return true;
}

// The median decode time of every dmc stream of |path| together, with the
// stage split; false and |error| when the file cannot be timed.
bool bench_file(const std::string& path, int runs, Json* out, std::string* error) {
  gltf::Document doc;
  Status st = gltf::load_document(path, &doc);
  if (!st.ok) return *error = st.message, false;
  std::vector<gltf::StreamRef> refs;
  st = gltf::find_streams(doc, &refs);
  if (!st.ok || refs.empty()) return *error = path + ": " + (st.ok ? "no dmc streams" : st.message), false;
  std::vector<StreamJob> jobs;
  uint64_t output_bytes = 0;
  std::set<std::string> versions;
  for (const auto& r : refs) {
    const gltf::Json& prim = doc.json["meshes"][size_t(r.mesh)]["primitives"][size_t(r.primitive)];
    gltf::BaseMesh base;
    st = gltf::read_base_mesh(doc, prim, &base);
    if (!st.ok) return *error = st.message, false;
    dmc_info info;
    const char* detail = nullptr;
    if (dmc_read_info(r.data, r.size, nullptr, &info, &detail) != DMC_OK)
      return *error = detail ? detail : "bad stream", false;
    versions.insert(std::to_string(info.bitstream_major) + "." + std::to_string(info.bitstream_minor));
    StreamJob j{r.data, r.size, base.triangles, base.positions(), std::vector<float>(info.output_floats)};
    output_bytes += info.output_bytes;
    jobs.push_back(std::move(j));
  }
  auto decode_all = [&](dmc_decode_timing* sum) {
    for (StreamJob& j : jobs) {
      dmc_decode_params p = {};
      p.indices = j.triangles.data();
      p.index_count = j.triangles.size();
      p.base_positions = j.base.data();
      p.targets = j.out.data();
      p.target_floats = j.out.size();
      dmc_decode_timing t = {};
      p.timing = sum ? &t : nullptr;
      if (dmc_decode(j.data, j.size, &p) != DMC_OK) return false;
      if (sum) {
        sum->header_ns += t.header_ns;
        sum->basis_ns += t.basis_ns;
        sum->traversal_ns += t.traversal_ns;
        sum->entropy_ns += t.entropy_ns;
        sum->prediction_ns += t.prediction_ns;
        sum->reconstruction_ns += t.reconstruction_ns;
      }
    }
    return true;
  };
  if (!decode_all(nullptr)) return *error = path + ": a stream does not decode", false;
  std::vector<double> total, stage[6];
  for (int r = 0; r < runs; ++r) {
    dmc_decode_timing t = {};
    auto t0 = Clock::now();
    decode_all(&t);
    total.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
    const uint64_t ns[6] = {t.header_ns, t.basis_ns, t.traversal_ns, t.entropy_ns, t.prediction_ns, t.reconstruction_ns};
    for (int i = 0; i < 6; ++i) stage[i].push_back(double(ns[i]) / 1e6);
  }
  double ms = median(total);
  std::string version;
  for (const std::string& v : versions) version += (version.empty() ? "" : ",") + v;
  Json j = {{"file", path},         {"bitstream", version},          {"runs", runs},
            {"streams", jobs.size()}, {"decode_ms", ms},               {"output_bytes", output_bytes},
            {"mb_per_s", double(output_bytes) / 1e6 / (ms / 1e3)}};
  static const char* names[6] = {"header", "basis", "traversal", "entropy", "prediction", "reconstruction"};
  for (int i = 0; i < 6; ++i) j["stages_ms"][names[i]] = median(stage[i]);
  *out = std::move(j);
  return true;
}

bool bench_meshopt(const std::string& path, int runs, Json* out, std::string* error) {
  std::vector<uint8_t> file;
  std::vector<MeshoptView> views;
  uint64_t float_bytes = 0;
  if (!meshopt_target_views(path, &file, &views, &float_bytes, error)) return *error = path + ": " + *error, false;
  if (!decode_meshopt(views)) return *error = "meshopt decoding failed", false;
  std::vector<double> mt;
  for (int r = 0; r < runs; ++r) {
    auto t0 = Clock::now();
    decode_meshopt(views);
    mt.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
  }
  double mms = median(mt);
  uint64_t raw = 0;
  for (const auto& v : views) raw += v.out.size();
  *out = {{"file", path}, {"decode_ms", mms}, {"decoded_bytes", raw}, {"float32_bytes", float_bytes},
          {"mb_per_s_float32", double(float_bytes) / 1e6 / (mms / 1e3)}};
  return true;
}

void print_text(const Json& j) {
  std::printf("%s: %zu stream(s), bitstream %s, %llu bytes of float32 targets: decode %.3f ms (median of %d), %.0f MB/s\n",
              j["file"].get<std::string>().c_str(), j["streams"].get<size_t>(), j["bitstream"].get<std::string>().c_str(),
              (unsigned long long)j["output_bytes"].get<uint64_t>(), j["decode_ms"].get<double>(), j["runs"].get<int>(),
              j["mb_per_s"].get<double>());
  std::printf("  stages (ms): basis %.3f, traversal %.3f, entropy %.3f, prediction %.3f, reconstruction %.3f\n",
              j["stages_ms"]["basis"].get<double>(), j["stages_ms"]["traversal"].get<double>(),
              j["stages_ms"]["entropy"].get<double>(), j["stages_ms"]["prediction"].get<double>(),
              j["stages_ms"]["reconstruction"].get<double>());
  if (j.contains("dmc_time_over_meshopt"))
    std::printf("  dmc takes %.2fx meshopt's time\n", j["dmc_time_over_meshopt"].get<double>());
}

}  // namespace

// Several files are timed in one process, one after the other (the same
// build timing, say, a 1.0 and a 2.0 file of one animation), and meshopt
// after them.
int run_bench(const BenchArgs& a) {
  Json files = Json::array();
  std::string error;
  for (const std::string& f : a.files) {
    Json j;
    if (!bench_file(f, a.runs, &j, &error)) return std::fprintf(stderr, "dmc: error: %s\n", error.c_str()), 1;
    files.push_back(std::move(j));
  }
  Json meshopt;
  if (!a.meshopt.empty()) {
    if (!bench_meshopt(a.meshopt, a.runs, &meshopt, &error))
      return std::fprintf(stderr, "dmc: error: %s\n", error.c_str()), 1;
    for (Json& j : files) j["dmc_time_over_meshopt"] = j["decode_ms"].get<double>() / meshopt["decode_ms"].get<double>();
  }
  if (a.json) {
    Json out = files.size() == 1 ? files[0] : Json{{"files", files}};
    if (!meshopt.is_null()) out["meshopt"] = meshopt;
    std::printf("%s\n", out.dump().c_str());
    return 0;
  }
  for (const Json& j : files) print_text(j);
  if (!meshopt.is_null())
    std::printf("meshopt on %s: %.3f ms, %.0f MB/s of float32-equivalent targets\n", a.meshopt.c_str(),
                meshopt["decode_ms"].get<double>(), meshopt["mb_per_s_float32"].get<double>());
  return 0;
}

}  // namespace cli
}  // namespace dmc
