// tests/malformed/ (bitstream 1.0) and tests/malformed/v2.0/ (2.0): one
// stream per rejection rule of spec/bitstream.md section 12 as it applies to
// that major (and controls on the limits that must decode), each with the
// dmc_result its manifest gives; the expectations were checked against the
// independent reference decoder (check_reference.py in each directory).
// Every case is a test of its own, named by corpus and file:
// v2_0/MalformedCase.GivesItsError/body_average_overrun.
#include <gtest/gtest.h>

#include <cctype>
#include <cstring>
#include <filesystem>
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

struct Corpus {
  const char* name;  // the test name prefix
  const char* dir;   // under tests/
};
const Corpus kV1 = {"v1_0", "malformed"}, kV2 = {"v2_0", "malformed/v2.0"};

std::string dir_of(const Corpus& c) { return std::string(DMC_TESTS_DIR) + "/" + c.dir; }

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
  if (b.size() < 12) return c;
  uint32_t V = u32(4), n = u32(8);
  EXPECT_EQ(b.size(), 12 + 4 * size_t(n) + 12 * size_t(V));
  if (b.size() != 12 + 4 * size_t(n) + 12 * size_t(V)) return c;
  c.indices.resize(n);
  std::memcpy(c.indices.data(), &b[12], 4 * size_t(n));
  c.base.resize(3 * size_t(V));
  std::memcpy(c.base.data(), &b[12 + 4 * size_t(n)], 12 * size_t(V));
  return c;
}

// The manifest, or null when it cannot be read (CorpusTest then fails).
Json manifest(const Corpus& c) {
  std::ifstream f(dir_of(c) + "/manifest.json", std::ios::binary);
  if (!f.good()) return Json();
  std::vector<uint8_t> b((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  return Json::parse(b.begin(), b.end(), nullptr, false);
}

struct Case {
  Corpus corpus;
  Json c;
};

std::vector<Case> cases_of(const Corpus& corpus) {
  std::vector<Case> out;
  Json m = manifest(corpus);
  if (m.is_object() && m.contains("cases"))
    for (const Json& c : m["cases"]) out.push_back({corpus, c});
  return out;
}

// A test name from the file name: "body-average-overrun.dmc" -> body_average_overrun.
std::string case_name(const ::testing::TestParamInfo<Case>& info) {
  std::string f = info.param.c.value("file", std::string("unnamed"));
  if (f.size() > 4 && f.compare(f.size() - 4, 4, ".dmc") == 0) f.resize(f.size() - 4);
  for (char& ch : f)
    if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
  return f;
}

const Context& context_of(const Corpus& corpus, const std::string& file) {
  static std::map<std::string, Context> loaded;
  const std::string path = dir_of(corpus) + "/" + file;
  auto it = loaded.find(path);
  if (it == loaded.end()) it = loaded.emplace(path, load_context(path)).first;
  return it->second;
}

bool set_limit(dmc_limits& lim, const std::string& key, const Json& v) {
  if (key == "max_vertices") lim.max_vertices = v.get<uint32_t>();
  else if (key == "max_triangles") lim.max_triangles = v.get<uint32_t>();
  else if (key == "max_targets") lim.max_targets = v.get<uint32_t>();
  else if (key == "max_basis_size") lim.max_basis_size = v.get<uint32_t>();
  else if (key == "max_output_bytes") lim.max_output_bytes = v.get<uint64_t>();
  else if (key == "max_work_per_byte") lim.max_work_per_byte = v.get<uint64_t>();
  else return false;
  return true;
}

void PrintTo(const Case& c, std::ostream* os) { *os << c.corpus.dir << "/" << c.c.value("file", std::string()); }

class MalformedCase : public ::testing::TestWithParam<Case> {};

TEST_P(MalformedCase, GivesItsError) {
  const Corpus& corpus = GetParam().corpus;
  const Json& c = GetParam().c;
  const std::string file = c["file"];
  SCOPED_TRACE(std::string(corpus.dir) + "/" + file + ": " + c["rule"].get<std::string>());
  const Context& ctx = context_of(corpus, manifest(corpus)["context"].get<std::string>());
  std::vector<uint8_t> bytes = read_file(dir_of(corpus) + "/" + file);
  // Exact-size copies of everything the decoder reads.
  std::unique_ptr<uint8_t[]> s(new uint8_t[bytes.size() + 1]);
  if (!bytes.empty()) std::memcpy(s.get(), bytes.data(), bytes.size());
  const uint8_t* data = bytes.empty() ? nullptr : s.get();
  dmc_limits lim;
  dmc_default_limits(&lim);
  const Json limits = c.value("limits", Json::object());
  for (auto it = limits.begin(); it != limits.end(); ++it)
    if (!set_limit(lim, it.key(), *it)) ADD_FAILURE() << "unknown limit " << it.key();
  const dmc_result expect = result_of(c["expect"]);
  dmc_info info;
  const char* detail = nullptr;
  dmc_result ri = dmc_read_info(data, bytes.size(), &lim, &info, &detail);
  if (c["stage"] == "header") {
    EXPECT_EQ(ri, expect) << "got " << dmc_result_string(ri) << ": " << (detail ? detail : "");
    EXPECT_NE(detail, nullptr);
  } else {
    ASSERT_EQ(ri, DMC_OK) << (detail ? detail : "");
  }
  if (c.value("info_only", false)) {
    EXPECT_EQ(expect, DMC_OK);
    return;
  }
  const bool mesh = c.value("mesh", true);
  std::unique_ptr<uint32_t[]> idx(new uint32_t[ctx.indices.size() + 1]);
  if (!ctx.indices.empty()) std::memcpy(idx.get(), ctx.indices.data(), ctx.indices.size() * 4);
  std::unique_ptr<float[]> base(new float[ctx.base.size() + 1]);
  if (!ctx.base.empty()) std::memcpy(base.get(), ctx.base.data(), ctx.base.size() * 4);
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
  } else {
    EXPECT_EQ(p.error_detail, nullptr);
  }
}

INSTANTIATE_TEST_SUITE_P(v1_0, MalformedCase, ::testing::ValuesIn(cases_of(kV1)), case_name);
INSTANTIATE_TEST_SUITE_P(v2_0, MalformedCase, ::testing::ValuesIn(cases_of(kV2)), case_name);

// Each manifest as a whole: enough cases, every file listed and every
// listed file present, every row of section 12's table covered (by rule
// prefix) and every dmc_result but DMC_ERR_OUT_OF_MEMORY expected.
struct Coverage {
  Corpus corpus;
  size_t min_cases;
  std::vector<std::string> rules;
};

const std::vector<std::string> kRules1 = {
    "fewer than 4 bytes", "fewer than 24 bytes", "wrong magic", "major other than 1", "predictor above 1",
    "flags not 0", "strategy above 3", "cost above 1", "a varint cut short", "a malformed varint", "V above 2^24",
    "M above 2^26", "T above 4096", "N above 1024", "output bytes", "3 V T N above", "T = 0", "N > 3T",
    "N > 0 with V = 0", "section_size[0] < 5", "3T > 4096", "N = 0 but", "section_size[1] < 5N", "3TN > 4096",
    "VN > 4096", "strategy 0 with a flag section", "strategy 1..3 without", "sections longer than the stream",
    "bytes after the last section", "CRC mismatch", "index count differs", "connectivity hash differs",
    "an index >= V", "base positions missing", "base hash mismatch", "a step not finite", "a step not in",
    "an order above 2", "a decoded value outside", "a bad reference vertex", "a section body not consumed",
    "a section body whose first byte"};

// Section 12 as it applies to 2.x: the 1.x rows that remain, the 2.x rows,
// and the controls on each 2.x limit.
const std::vector<std::string> kRules2 = {
    "fewer than 4 bytes", "fewer than 24 bytes", "no stream at all", "wrong magic", "major other than 1 or 2",
    "2.x header field, minor 0: flags not 0", "2.x header field, minor 0: strategy above 3",
    "2.x header field, minor 0: cost above 1", "2.x header field, minor 0: predictor above 1",
    "2.x header field, minor above 0: flags not 0", "2.x header field, minor above 0: strategy above 3",
    "2.x header field, minor above 0: cost above 1", "2.x header field, minor above 0: predictor above 1",
    "2.x header field, minor above 0, checked before the varints", "a varint cut short", "a malformed varint",
    "V above 2^24", "M above 2^26", "T above 4096", "N above 1024", "output bytes 12 V T above 2^32",
    "output bytes 12 V T above 2^32, before the counts", "3 V T N above 2^22", "3 V T N above the caller's",
    "T = 0", "N > 3T", "N > 0 with V = 0", "2.x: N > 65535", "control: 2.x: N = 65535",
    "sections longer than the stream", "bytes after the last section", "CRC mismatch",
    "2.x: section_size[0] < 9", "2.x: section_size[0] - 5 odd", "2.x: 3T > 16384", "control: 2.x: 3T = 16384",
    "N = 0 but", "2.x: section_size[1] < 5N + 4", "2.x: section_size[1] - 5N odd", "2.x: 3TN > 16384",
    "control: 2.x: 3TN = 16384", "2.x: section_size[3] < 4", "2.x: section_size[3] odd", "2.x: V > 16384",
    "control: 2.x: V = 16384", "control: 2.x bounds V, not V N", "strategy 0 with a flag section",
    "strategy 1..3 without a flag section", "2.x: strategy 1..3 and section_size[2] < 4",
    "2.x: strategy 1..3 and section_size[2] odd", "output buffer one float short", "index count differs",
    "connectivity hash differs", "no indices for a stream with triangles", "an index >= V",
    "base positions missing", "base hash mismatch", "control: predictor 0 needs no base",
    "control: N = 0, the caller's indices are not checked", "a step not finite", "a step not in",
    "an order above 2", "a decoded value outside", "a bad reference vertex", "a section body not consumed exactly",
    "2.x: a rANS body shorter than 4 bytes", "2.x: a section size of odd length",
    "2.x: a section body whose initial state is below 2^16", "2.x: a section body whose final state is not 2^16",
    "control: a flag body of the state 2^16 alone", "2.x: an escaped exponent above 26 (average",
    "2.x: an escaped exponent above 26 (last basis", "2.x: an escaped exponent above 26 (a gate residual",
    "control: an escaped exponent of 26 (average", "control: an escaped exponent of 26 (last basis",
    "control: an escaped exponent of 26 (a gate residual", "2.x: a group count above ceil(N / 8)",
    "2.x: a group count below 0", "control: group counts 0 and ceil(N / 8)", "control: the context stream (S2",
    "control: the context stream (S0", "control: N = 0, every vertex is the average",
    "control: any minor of major 2", "control: a reference of 17 bits"};

// Readable parameters in gtest's messages.
void PrintTo(const Coverage& c, std::ostream* os) { *os << c.corpus.dir; }

class MalformedCorpus : public ::testing::TestWithParam<Coverage> {};

TEST_P(MalformedCorpus, IsComplete) {
  const Coverage& cov = GetParam();
  Json m = manifest(cov.corpus);
  ASSERT_TRUE(m.is_object() && m.contains("cases")) << dir_of(cov.corpus) << "/manifest.json";
  EXPECT_GE(m["cases"].size(), cov.min_cases);
  std::set<std::string> rules, codes, files;
  for (const Json& c : m["cases"]) {
    rules.insert(c["rule"].get<std::string>());
    codes.insert(c["expect"].get<std::string>());
    EXPECT_TRUE(files.insert(c["file"].get<std::string>()).second) << "listed twice: " << c["file"];
    EXPECT_TRUE(c["stage"] == "header" || c["stage"] == "decode") << c["file"];
  }
  auto has = [&](const std::string& prefix) {
    for (const std::string& r : rules)
      if (r.compare(0, prefix.size(), prefix) == 0) return true;
    return false;
  };
  for (const std::string& rule : cov.rules) EXPECT_TRUE(has(rule)) << rule;
  EXPECT_EQ(codes.size(), 11u);  // every dmc_result but DMC_ERR_OUT_OF_MEMORY
  // Every stream of the directory is a case.
  for (const auto& e : std::filesystem::directory_iterator(dir_of(cov.corpus))) {
    if (e.is_regular_file() && e.path().extension() == ".dmc") {
      EXPECT_EQ(files.count(e.path().filename().string()), 1u) << "not in the manifest: " << e.path();
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Corpora, MalformedCorpus,
                         ::testing::Values(Coverage{kV1, 90, kRules1}, Coverage{kV2, 170, kRules2}),
                         [](const ::testing::TestParamInfo<Coverage>& info) {
                           return std::string(info.param.corpus.name);
                         });

}  // namespace
}  // namespace dmc
