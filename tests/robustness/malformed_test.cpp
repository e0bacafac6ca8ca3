// tests/malformed/: one stream per rejection rule of spec/bitstream.md
// section 12 (and controls on the limits that must decode), each with the
// dmc_result the manifest gives; the expectations were checked against the
// independent reference decoder (tests/malformed/check_reference.py).
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "dmc/dmc_decode.h"
#include "gltf/document.h"

namespace dmc {
namespace {

using gltf::Json;

std::string dir() { return std::string(DMC_TESTS_DIR) + "/malformed"; }

std::vector<uint8_t> read_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  EXPECT_TRUE(f.good()) << path;
  return std::vector<uint8_t>((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

dmc_result result_of(const std::string& name) {
  static const std::map<std::string, dmc_result> names = {
      {"DMC_OK", DMC_OK},
      {"DMC_ERR_INVALID_ARGUMENT", DMC_ERR_INVALID_ARGUMENT},
      {"DMC_ERR_TRUNCATED", DMC_ERR_TRUNCATED},
      {"DMC_ERR_BAD_MAGIC", DMC_ERR_BAD_MAGIC},
      {"DMC_ERR_UNSUPPORTED_VERSION", DMC_ERR_UNSUPPORTED_VERSION},
      {"DMC_ERR_CORRUPT", DMC_ERR_CORRUPT},
      {"DMC_ERR_LIMIT", DMC_ERR_LIMIT},
      {"DMC_ERR_OUT_OF_MEMORY", DMC_ERR_OUT_OF_MEMORY},
      {"DMC_ERR_CONNECTIVITY_MISMATCH", DMC_ERR_CONNECTIVITY_MISMATCH},
      {"DMC_ERR_BUFFER_TOO_SMALL", DMC_ERR_BUFFER_TOO_SMALL},
      {"DMC_ERR_TRAILING_DATA", DMC_ERR_TRAILING_DATA},
      {"DMC_ERR_BASE_MISMATCH", DMC_ERR_BASE_MISMATCH}};
  auto it = names.find(name);
  EXPECT_NE(it, names.end()) << name;
  return it == names.end() ? DMC_OK : it->second;
}

struct Context {
  std::vector<uint32_t> indices;
  std::vector<float> base;
};

Context load_context(const std::string& path) {
  std::vector<uint8_t> b = read_file(path);
  Context c;
  auto u32 = [&](size_t at) {
    uint32_t v;
    std::memcpy(&v, &b[at], 4);
    return v;
  };
  EXPECT_TRUE(b.size() >= 12 && std::memcmp(b.data(), "DMCX", 4) == 0);
  uint32_t V = u32(4), n = u32(8);
  EXPECT_EQ(b.size(), 12 + 4 * size_t(n) + 12 * size_t(V));
  c.indices.resize(n);
  std::memcpy(c.indices.data(), &b[12], 4 * size_t(n));
  c.base.resize(3 * size_t(V));
  std::memcpy(c.base.data(), &b[12 + 4 * size_t(n)], 12 * size_t(V));
  return c;
}

Json manifest() {
  std::vector<uint8_t> b = read_file(dir() + "/manifest.json");
  return Json::parse(b.begin(), b.end());
}

TEST(Malformed, EveryCaseGivesItsError) {
  Json m = manifest();
  Context ctx = load_context(dir() + "/" + m["context"].get<std::string>());
  size_t n = 0;
  for (const Json& c : m["cases"]) {
    const std::string file = c["file"];
    SCOPED_TRACE(file + ": " + c["rule"].get<std::string>());
    std::vector<uint8_t> bytes = read_file(dir() + "/" + file);
    // Exact-size copies of everything the decoder reads.
    std::unique_ptr<uint8_t[]> s(new uint8_t[bytes.size() + 1]);
    if (!bytes.empty()) std::memcpy(s.get(), bytes.data(), bytes.size());
    const uint8_t* data = bytes.empty() ? nullptr : s.get();
    dmc_limits lim;
    dmc_default_limits(&lim);
    const Json limits = c.value("limits", Json::object());
    for (auto it = limits.begin(); it != limits.end(); ++it) {
      if (it.key() == "max_vertices") lim.max_vertices = it->get<uint32_t>();
      else if (it.key() == "max_targets") lim.max_targets = it->get<uint32_t>();
      else if (it.key() == "max_work_per_byte") lim.max_work_per_byte = it->get<uint64_t>();
      else ADD_FAILURE() << "unknown limit " << it.key();
    }
    const dmc_result expect = result_of(c["expect"]);
    dmc_info info;
    const char* detail = nullptr;
    dmc_result ri = dmc_read_info(data, bytes.size(), &lim, &info, &detail);
    if (c["stage"] == "header") {
      EXPECT_EQ(ri, expect);
      EXPECT_NE(detail, nullptr);
    } else {
      ASSERT_EQ(ri, DMC_OK) << (detail ? detail : "");
    }
    if (c.value("info_only", false)) {
      ++n;
      continue;
    }
    const bool mesh = c.value("mesh", true);
    std::unique_ptr<uint32_t[]> idx(new uint32_t[ctx.indices.size()]);
    std::memcpy(idx.get(), ctx.indices.data(), ctx.indices.size() * 4);
    std::unique_ptr<float[]> base(new float[ctx.base.size()]);
    std::memcpy(base.get(), ctx.base.data(), ctx.base.size() * 4);
    const uint64_t floats = ri == DMC_OK ? info.output_floats : 3;
    std::unique_ptr<float[]> out(new float[floats + 1]);
    dmc_decode_params p = {};
    if (mesh && c.value("indices", true)) {
      p.indices = idx.get();
      p.index_count = ctx.indices.size();
    }
    if (mesh && c.value("base", true)) p.base_positions = base.get();
    p.targets = out.get();
    p.target_floats = floats - (c.value("targets", std::string()) == "short" ? 1 : 0);
    p.limits = &lim;
    dmc_result r = dmc_decode(data, bytes.size(), &p);
    EXPECT_EQ(r, expect) << "got " << dmc_result_string(r) << ": " << (p.error_detail ? p.error_detail : "");
    if (r != DMC_OK) {
      EXPECT_NE(p.error_detail, nullptr);
    }
    ++n;
  }
  EXPECT_GE(n, 90u);
}

// Every row of the rejection table of section 12 has a case.
TEST(Malformed, CoverSection12) {
  Json m = manifest();
  std::set<std::string> rules, codes;
  for (const Json& c : m["cases"]) {
    rules.insert(c["rule"].get<std::string>());
    codes.insert(c["expect"].get<std::string>());
  }
  auto has = [&](const std::string& prefix) {
    for (const std::string& r : rules)
      if (r.compare(0, prefix.size(), prefix) == 0) return true;
    return false;
  };
  for (const char* rule :
       {"fewer than 4 bytes", "fewer than 24 bytes", "wrong magic", "major other than 1", "predictor above 1",
        "flags not 0", "strategy above 3", "cost above 1", "a varint cut short", "a malformed varint", "V above 2^24",
        "M above 2^26", "T above 4096", "N above 1024", "output bytes", "3 V T N above", "T = 0", "N > 3T",
        "N > 0 with V = 0", "section_size[0] < 5", "3T > 4096", "N = 0 but", "section_size[1] < 5N", "3TN > 4096",
        "VN > 4096", "strategy 0 with a flag section", "strategy 1..3 without", "sections longer than the stream",
        "bytes after the last section", "CRC mismatch", "index count differs", "connectivity hash differs",
        "an index >= V", "base positions missing", "base hash mismatch", "a step not finite", "a step not in",
        "an order above 2", "a decoded value outside", "a bad reference vertex", "a section body not consumed",
        "a section body whose first byte"})
    EXPECT_TRUE(has(rule)) << rule;
  EXPECT_EQ(codes.size(), 11u);  // every dmc_result but DMC_ERR_OUT_OF_MEMORY
}

}  // namespace
}  // namespace dmc
