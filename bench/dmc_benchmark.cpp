// Google Benchmark suite: the decoder stage by stage (the same split as
// `dmc bench`), meshopt's vertex codec on the same targets beside it, and the
// encoder's stages. Inputs are the bundled samples and, where present, the
// paper's datasets at their middle error level (../shared/data).
//
//   cmake -B build -DDMC_BUILD_BENCHMARKS=ON && make -C build dmc_benchmark
//   build/bench/dmc_benchmark --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>
#include <meshoptimizer.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "dmc/dmc_decode.h"
#include "dmc/dmc_encode.h"
#include "encode/pca.h"
#include "gltf/accessor.h"
#include "gltf/document.h"
#include "gltf/morph_file.h"

namespace {

struct Input {
  std::string name;
  double error_pct;
  dmc::MorphPrimitive prim;
  std::vector<uint8_t> stream;
  dmc::EncodeStats stats;
  std::vector<float> out;
  // meshopt: the targets quantised to 16 bits per component with the step
  // dmc's error target allows (as gltfpack -vp does), stride 8.
  std::vector<uint8_t> meshopt;
  std::vector<uint8_t> meshopt_out;
  size_t meshopt_count = 0;
};

bool exists(const std::string& p) {
  FILE* f = std::fopen(p.c_str(), "rb");
  if (f) std::fclose(f);
  return f != nullptr;
}

bool load(const std::string& path, dmc::MorphPrimitive* m) {
  dmc::gltf::Document doc;
  if (!dmc::gltf::load_document(path, &doc).ok) return false;
  std::vector<dmc::gltf::MorphFrames> frames;
  if (!dmc::gltf::extract_frames(doc, &frames).ok || frames.empty()) return false;
  m->vertex_count = frames[0].vertex_count;
  m->base = frames[0].base;
  m->targets = frames[0].targets;
  return dmc::gltf::primitive_triangles(doc, doc.json["meshes"][0]["primitives"][0], m->vertex_count, &m->indices).ok;
}

void make_meshopt(Input* in) {
  const auto& t = in->prim.targets;
  float lo = 0, hi = 0;
  for (float x : t) lo = std::min(lo, x), hi = std::max(hi, x);
  float scale = hi > lo ? 65534.0f / (hi - lo) : 1.0f;
  in->meshopt_count = t.size() / 3;
  std::vector<int16_t> q(in->meshopt_count * 4, 0);
  for (size_t i = 0; i < in->meshopt_count; ++i)
    for (int a = 0; a < 3; ++a) q[4 * i + a] = int16_t(std::lround((t[3 * i + a] - lo) * scale) - 32767);
  in->meshopt.resize(meshopt_encodeVertexBufferBound(in->meshopt_count, 8));
  in->meshopt.resize(meshopt_encodeVertexBuffer(in->meshopt.data(), in->meshopt.size(), q.data(), in->meshopt_count, 8));
  in->meshopt_out.resize(in->meshopt_count * 8);
}

std::vector<std::unique_ptr<Input>>& inputs() {
  static std::vector<std::unique_ptr<Input>> all;
  return all;
}

void add_input(const std::string& name, const std::string& path, double error_pct) {
  auto in = std::make_unique<Input>();
  in->name = name;
  in->error_pct = error_pct;
  if (!exists(path) || !load(path, &in->prim)) return;
  dmc::EncodeOptions o;
  o.error_pct = error_pct;
  dmc::Status st = dmc::encode_morph(in->prim, o, &in->stream, &in->stats);
  if (!st.ok) {
    std::fprintf(stderr, "%s: %s\n", path.c_str(), st.message.c_str());
    return;
  }
  in->out.resize(in->prim.targets.size());
  make_meshopt(in.get());
  inputs().push_back(std::move(in));
}

dmc_decode_params params(Input& in, dmc_decode_timing* timing) {
  dmc_decode_params p = {};
  p.indices = in.prim.indices.data();
  p.index_count = in.prim.indices.size();
  p.base_positions = in.prim.base.data();
  p.targets = in.out.data();
  p.target_floats = in.out.size();
  p.timing = timing;
  return p;
}

void BM_Decode(benchmark::State& state, Input* in) {
  for (auto _ : state) {
    dmc_decode_params p = params(*in, nullptr);
    if (dmc_decode(in->stream.data(), in->stream.size(), &p) != DMC_OK) state.SkipWithError("decode failed");
    benchmark::DoNotOptimize(in->out.data());
  }
  state.SetBytesProcessed(int64_t(state.iterations()) * int64_t(in->out.size() * 4));
}

// One stage of a full decode, timed by the decoder's own clock.
void BM_Stage(benchmark::State& state, Input* in, int stage) {
  for (auto _ : state) {
    dmc_decode_timing t = {};
    dmc_decode_params p = params(*in, &t);
    if (dmc_decode(in->stream.data(), in->stream.size(), &p) != DMC_OK) state.SkipWithError("decode failed");
    const uint64_t ns[] = {t.entropy_ns, t.traversal_ns + t.prediction_ns, t.basis_ns + t.reconstruction_ns};
    state.SetIterationTime(double(ns[stage]) * 1e-9);
  }
}

void BM_Meshopt(benchmark::State& state, Input* in) {
  for (auto _ : state) {
    if (meshopt_decodeVertexBuffer(in->meshopt_out.data(), in->meshopt_count, 8, in->meshopt.data(),
                                   in->meshopt.size()) != 0)
      state.SkipWithError("meshopt decode failed");
    benchmark::DoNotOptimize(in->meshopt_out.data());
  }
  state.SetBytesProcessed(int64_t(state.iterations()) * int64_t(in->meshopt_count * 12));
}

void BM_Pca(benchmark::State& state, Input* in) {
  const auto& m = in->prim;
  const std::vector<float>& disp = m.targets;
  for (auto _ : state) {
    dmc::Pca p = dmc::compute_pca(disp.data(), m.vertex_count, m.target_count(), int(state.range(0)));
    benchmark::DoNotOptimize(p.values.data());
  }
}

void BM_EncodeFixed(benchmark::State& state, Input* in) {
  dmc::EncodeOptions o;
  o.mode = dmc::RateMode::kFixed;
  o.basis_size = in->stats.basis_size;
  o.quant_bits = in->stats.quant_bits;
  std::vector<uint8_t> s;
  for (auto _ : state) {
    if (!dmc::encode_morph(in->prim, o, &s, nullptr).ok) state.SkipWithError("encode failed");
  }
}

void BM_EncodeRateSearch(benchmark::State& state, Input* in) {
  dmc::EncodeOptions o;
  o.error_pct = in->error_pct;
  std::vector<uint8_t> s;
  for (auto _ : state) {
    if (!dmc::encode_morph(in->prim, o, &s, nullptr).ok) state.SkipWithError("encode failed");
  }
}

void register_all() {
  const std::string samples = DMC_SAMPLES_DIR, data = DMC_SHARED_DATA_DIR;
  add_input("blob-moon", samples + "/blob-moon.glb", 0.05);
  add_input("wave-sheet", samples + "/wave-sheet.glb", 0.05);
  // The paper's middle error level of Table 1 for each shipped set.
  add_input("horse-gallop", data + "/horse-gallop.glb", 0.138);
  add_input("dance", data + "/dance.glb", 0.008);
  add_input("cow", data + "/cow.glb", 0.068);
  add_input("chicken", data + "/chicken.glb", 0.017);
  if (inputs().size() <= 2) std::fprintf(stderr, "../shared/data not present: samples only\n");
  static const char* stages[] = {"entropy", "traversal_prediction", "reconstruction"};
  for (auto& p : inputs()) {
    Input* in = p.get();
    const std::string n = in->name;
    benchmark::RegisterBenchmark(("decode/" + n).c_str(), BM_Decode, in)->Unit(benchmark::kMillisecond);
    for (int s = 0; s < 3; ++s)
      benchmark::RegisterBenchmark(("decode_stage/" + std::string(stages[s]) + "/" + n).c_str(), BM_Stage, in, s)
          ->UseManualTime()
          ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(("meshopt_decode/" + n).c_str(), BM_Meshopt, in)->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(("encode_pca/" + n).c_str(), BM_Pca, in)
        ->Arg(1)
        ->Arg(2)
        ->Unit(benchmark::kMillisecond)
        ->Iterations(3);
    benchmark::RegisterBenchmark(("encode_fixed/" + n).c_str(), BM_EncodeFixed, in)
        ->Unit(benchmark::kMillisecond)
        ->Iterations(3);
    benchmark::RegisterBenchmark(("encode_rate_search/" + n).c_str(), BM_EncodeRateSearch, in)
        ->Unit(benchmark::kMillisecond)
        ->Iterations(1);
  }
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  register_all();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
