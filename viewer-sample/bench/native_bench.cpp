// Native reference for the benchmark: dmc_decode on the raw inputs that
// bench/prepare.mjs writes (NAME.s<i>.{stream,tris,base}.bin), cold run then
// the median of RUNS. Built by bench/run-bench.sh with the decoder's flags.
// Usage: native_bench OUT_DIR/NAME RUNS
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "dmc/dmc_decode.h"

static bool read_file(const std::string& path, std::vector<char>* out) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return false;
  out->assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
  return true;
}

int main(int argc, char** argv) {
  if (argc < 3) { std::fprintf(stderr, "usage: native_bench PREFIX RUNS\n"); return 2; }
  const std::string prefix = argv[1];
  const int runs = std::atoi(argv[2]);
  struct Job { std::vector<char> stream, tris, base; dmc_info info; };
  std::vector<Job> jobs;
  for (int i = 0;; ++i) {
    Job j;
    std::string p = prefix + ".s" + std::to_string(i);
    if (!read_file(p + ".stream.bin", &j.stream)) break;
    if (!read_file(p + ".tris.bin", &j.tris) || !read_file(p + ".base.bin", &j.base)) return 1;
    if (dmc_read_info(j.stream.data(), j.stream.size(), nullptr, &j.info, nullptr) != DMC_OK) return 1;
    jobs.push_back(std::move(j));
  }
  if (jobs.empty()) { std::fprintf(stderr, "no inputs at %s.s0.*\n", prefix.c_str()); return 1; }
  std::vector<double> ms;
  std::vector<std::vector<double>> stage_ms(6);
  uint64_t floats = 0;
  for (int r = 0; r <= runs; ++r) {
    auto t0 = std::chrono::steady_clock::now();
    double stages[6] = {0, 0, 0, 0, 0, 0};
    for (Job& j : jobs) {
      dmc_decode_timing timing = {};
      std::vector<float> out(j.info.output_floats);  // a fresh array, as a loader needs
      dmc_decode_params p = {};
      p.indices = reinterpret_cast<const uint32_t*>(j.tris.data());
      p.index_count = j.tris.size() / 4;
      p.base_positions = reinterpret_cast<const float*>(j.base.data());
      p.targets = out.data();
      p.target_floats = out.size();
      p.timing = &timing;
      if (dmc_decode(j.stream.data(), j.stream.size(), &p) != DMC_OK) {
        std::fprintf(stderr, "decode failed: %s\n", p.error_detail ? p.error_detail : "");
        return 1;
      }
      if (r == 0) floats += out.size();
      const uint64_t ns[6] = {timing.header_ns, timing.basis_ns, timing.traversal_ns,
                              timing.entropy_ns, timing.prediction_ns, timing.reconstruction_ns};
      for (int i = 0; i < 6; ++i) stages[i] += ns[i] / 1e6;
    }
    if (r > 0)
      for (int i = 0; i < 6; ++i) stage_ms[i].push_back(stages[i]);
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  std::vector<double> warm(ms.begin() + 1, ms.end());
  std::sort(warm.begin(), warm.end());
  size_t n = warm.size();
  double med = n % 2 ? warm[n / 2] : (warm[n / 2 - 1] + warm[n / 2]) / 2;
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    size_t k = v.size();
    return k % 2 ? v[k / 2] : (v[k / 2 - 1] + v[k / 2]) / 2;
  };
  const char* names[6] = {"header", "basis", "traversal", "entropy", "prediction", "reconstruction"};
  std::printf("{\"coldMs\":%.4f,\"medianMs\":%.4f,\"float32Bytes\":%llu,\"mbPerS\":%.3f,\"stagesMs\":{", ms[0], med,
              (unsigned long long)(floats * 4), floats * 4 / 1e6 / (med / 1e3));
  for (int i = 0; i < 6; ++i) std::printf("%s\"%s\":%.4f", i ? "," : "", names[i], median(stage_ms[i]));
  std::printf("}}\n");
  return 0;
}
