// fuzz_decode: the stream decoder on raw bytes.
//
// The input is a dmc stream. Its connectivity_hash field (bytes 12..15) is
// used as the seed of the mesh it is decoded against (fuzz_common.h
// make_mesh, with the V and M of the header) and then replaced by that
// mesh's real hash, and for predictor 1 the base_hash field by the real base
// hash, so that mutations get past the hash checks and reach the traversal.
// The top four seed bits pick a misuse (wrong index count, no base, buffers
// one short, an out-of-range index) whose error code is checked.
//
// Checked on every input: dmc_read_info with the default limits stays within
// the bounds of tests/robustness/decoder_bounds.h (memory and work the bytes
// justify); dmc_decode gives the same header error as dmc_read_info, an
// error detail with every error, and on success the same output bit for bit
// with decoder-owned and caller-owned (exact-size) scratch.
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <vector>

#include "decoder_bounds.h"
#include "dmc/dmc_decode.h"
#include "fuzz_common.h"

using namespace dmc;
using namespace dmc::fuzz;

namespace {

struct Aligned {
  void* p = nullptr;
  explicit Aligned(size_t n) {
    if (posix_memalign(&p, 16, n ? n : 16) != 0) p = nullptr;
  }
  ~Aligned() { std::free(p); }
};

// Inputs may claim a lot; the harness decodes with these (the defaults are
// covered by dmc_read_info and the bounds check).
dmc_limits harness_limits() {
  dmc_limits l;
  dmc_default_limits(&l);
  l.max_vertices = 1u << 14;
  l.max_triangles = 1u << 15;
  l.max_output_bytes = uint64_t(1) << 24;
  l.max_work_per_byte = uint64_t(1) << 14;
  return l;
}

enum Misuse : uint32_t {
  kNone = 0,
  kShortIndices = 9,
  kNoBase = 10,
  kShortTargets = 11,
  kShortScratch = 12,
  kIndexOutOfRange = 13,
  kWrongBase = 14,
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > (1u << 16)) return 0;
  std::vector<uint8_t> s(data, data + size);
  reseal(s);

  // 1. The header with the default limits: counts are refused or stay within
  //    what the bytes justify.
  dmc_limits defaults;
  dmc_default_limits(&defaults);
  dmc_info info;
  const char* detail = nullptr;
  dmc_result r = dmc_read_info(s.empty() ? nullptr : s.data(), s.size(), nullptr, &info, &detail);
  if (s.empty()) {
    FUZZ_CHECK(r == DMC_ERR_INVALID_ARGUMENT);
    return 0;
  }
  if (r == DMC_OK) {
    FUZZ_CHECK(detail == nullptr);
    const char* broken = bounds::check(info, s.size(), defaults);
    if (broken) std::fprintf(stderr, "bound broken: %s\n", broken);
    FUZZ_CHECK(broken == nullptr);
  } else {
    FUZZ_CHECK(detail != nullptr);
  }

  // 2. The harness limits; dmc_decode must refuse what dmc_read_info refuses,
  //    with the same code, before it looks at its other inputs.
  const dmc_limits lim = harness_limits();
  r = dmc_read_info(s.data(), s.size(), &lim, &info, &detail);
  if (r != DMC_OK) {
    float dummy = 0;
    dmc_decode_params p = {};
    p.targets = &dummy;
    p.limits = &lim;
    FUZZ_CHECK(dmc_decode(s.data(), s.size(), &p) == r);
    FUZZ_CHECK(p.error_detail != nullptr);
    return 0;
  }
  FUZZ_CHECK(bounds::check(info, s.size(), lim) == nullptr);

  // 3. A mesh for the stream, and hashes that match it.
  const uint32_t seed = le32(&s[12]);
  const uint32_t V = info.vertex_count, M = info.triangle_count, N = info.basis_size;
  std::vector<uint32_t> indices;
  std::vector<float> base;
  make_mesh(seed, V, M, &indices, &base);
  const uint32_t misuse = seed >> 28;
  if (misuse == kIndexOutOfRange && !indices.empty()) indices[indices.size() / 2] = V + (seed & 0xFF);
  put_le32(&s[12], dmc_connectivity_hash(indices.data(), indices.size()));
  if (info.predictor == 1 && misuse != kWrongBase) put_le32(&s[16], dmc_base_hash(base.data(), base.size()));
  reseal(s);

  // Exact-size copies of everything the decoder reads or writes.
  std::unique_ptr<uint32_t[]> idx(new uint32_t[indices.size() + 1]);
  if (!indices.empty()) std::memcpy(idx.get(), indices.data(), indices.size() * 4);
  std::unique_ptr<float[]> pos(new float[base.size() + 1]);
  if (!base.empty()) std::memcpy(pos.get(), base.data(), base.size() * 4);
  const size_t out_floats = size_t(info.output_floats);
  std::unique_ptr<float[]> out(new float[out_floats + 1]);
  Aligned scratch(size_t(info.scratch_bytes));
  FUZZ_CHECK(scratch.p != nullptr);

  dmc_decode_params p = {};
  p.indices = idx.get();
  p.index_count = indices.size();
  p.base_positions = pos.get();
  p.targets = out.get();
  p.target_floats = out_floats;
  p.limits = &lim;
  const bool caller_scratch = (seed >> 27) & 1;
  if (caller_scratch) {
    p.scratch = scratch.p;
    p.scratch_size = size_t(info.scratch_bytes);
  }
  dmc_result expected = DMC_OK;  // when the misuse decides the outcome
  switch (misuse) {
    case kShortIndices:
      if (N > 0 && M > 0) {
        p.index_count -= 3;
        expected = DMC_ERR_CONNECTIVITY_MISMATCH;
      }
      break;
    case kNoBase:
      p.base_positions = nullptr;
      if (N > 0 && info.predictor == 1) expected = DMC_ERR_INVALID_ARGUMENT;
      break;
    case kShortTargets:
      if (out_floats > 0) {
        p.target_floats = out_floats - 1;
        expected = DMC_ERR_BUFFER_TOO_SMALL;
      }
      break;
    case kShortScratch:
      p.scratch = scratch.p;
      p.scratch_size = size_t(info.scratch_bytes) - 1;
      expected = DMC_ERR_BUFFER_TOO_SMALL;
      break;
    case kWrongBase:
      if (N > 0 && info.predictor == 1 && dmc_base_hash(base.data(), base.size()) != le32(&s[16]))
        expected = DMC_ERR_BASE_MISMATCH;
      break;
    default:
      break;
  }
  r = dmc_decode(s.data(), s.size(), &p);
  if (std::getenv("DMC_FUZZ_VERBOSE"))
    std::fprintf(stderr, "V=%u M=%u T=%u N=%u predictor=%u misuse=%u: %s (%s)\n", V, M, info.target_count, N,
                 info.predictor, misuse, dmc_result_string(r), p.error_detail ? p.error_detail : "");
  if (r != DMC_OK) FUZZ_CHECK(p.error_detail != nullptr);
  else FUZZ_CHECK(p.error_detail == nullptr);
  if (expected != DMC_OK) FUZZ_CHECK(r == expected);
  // Errors after the header are only these.
  FUZZ_CHECK(r == DMC_OK || r == DMC_ERR_CORRUPT || r == DMC_ERR_INVALID_ARGUMENT ||
             r == DMC_ERR_CONNECTIVITY_MISMATCH || r == DMC_ERR_BUFFER_TOO_SMALL ||
             r == DMC_ERR_BASE_MISMATCH);
  if (misuse == kIndexOutOfRange && N > 0 && M > 0) FUZZ_CHECK(r == DMC_ERR_INVALID_ARGUMENT || r == DMC_ERR_CORRUPT);
  if (r != DMC_OK || out_floats == 0) return 0;

  // 4. A successful decode is deterministic and independent of who owns
  //    the scratch memory.
  std::unique_ptr<float[]> again(new float[out_floats]);
  p.targets = again.get();
  p.target_floats = out_floats;
  p.scratch = caller_scratch ? nullptr : scratch.p;
  p.scratch_size = caller_scratch ? 0 : size_t(info.scratch_bytes);
  FUZZ_CHECK(dmc_decode(s.data(), s.size(), &p) == DMC_OK);
  FUZZ_CHECK(std::memcmp(out.get(), again.get(), out_floats * sizeof(float)) == 0);
  return 0;
}
