// tests/malformed-gltf/: broken glTF/GLB inputs through the dmc command.
// Each must fail with exit status 1, a single line "dmc: error: ..." on
// stderr naming the problem (the manifest gives a phrase it must contain),
// and leave no output file and no temporary file behind. The other commands
// that read a file must not crash on it either.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "gltf/document.h"

namespace dmc {
namespace {

namespace fs = std::filesystem;
using gltf::Json;

std::string dir() { return std::string(DMC_TESTS_DIR) + "/malformed-gltf"; }

struct TempDir {
  fs::path path;
  TempDir() {
    char tmpl[] = "/tmp/dmc_malformed_XXXXXX";
    path = mkdtemp(tmpl);
  }
  ~TempDir() { fs::remove_all(path); }
  size_t entries() const { return size_t(std::distance(fs::directory_iterator(path), fs::directory_iterator())); }
};

struct CliRun {
  int status = -1;  // exit status, or -1 when killed by a signal
  std::string err;  // stderr
};

CliRun run(const std::string& args, const TempDir& tmp) {
  std::string errfile = (tmp.path / "stderr.txt").string();
  std::string cmd = std::string(DMC_CLI) + " " + args + " >/dev/null 2>" + errfile;
  int st = std::system(cmd.c_str());
  CliRun r;
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  std::ifstream f(errfile);
  r.err.assign((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  fs::remove(errfile);
  return r;
}

// One line, "dmc: error: " first, a newline last and nowhere else.
bool one_error_line(const std::string& e) {
  return e.rfind("dmc: error: ", 0) == 0 && e.size() > 13 && e.back() == '\n' &&
         e.find('\n') == e.size() - 1;
}

Json manifest() {
  std::ifstream f(dir() + "/manifest.json");
  return Json::parse(std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>()));
}

TEST(MalformedGltf, RefusedClearlyWithNoOutput) {
  Json m = manifest();
  ASSERT_GE(m["cases"].size(), 30u);
  for (const Json& c : m["cases"]) {
    const std::string file = dir() + "/" + c["file"].get<std::string>();
    const std::string command = c["command"];
    SCOPED_TRACE(c["file"].get<std::string>() + " (" + c["about"].get<std::string>() + ")");
    TempDir tmp;
    const std::string out = (tmp.path / "out.glb").string();
    std::string args = command + " " + file;
    if (command == "encode") args += " -o " + out + " --bits 4 --basis 2 --threads 1";
    if (command == "decode") args += " -o " + out;
    if (c.contains("args")) args += " " + c["args"].get<std::string>();
    CliRun r = run(args, tmp);
    EXPECT_EQ(r.status, 1) << r.err;
    EXPECT_TRUE(one_error_line(r.err)) << r.err;
    bool says = false;  // one of the '|'-separated phrases
    std::string phrases = c["message"];
    for (size_t at = 0;;) {
      size_t bar = phrases.find('|', at);
      says = says || r.err.find(phrases.substr(at, bar - at)) != std::string::npos;
      if (bar == std::string::npos) break;
      at = bar + 1;
    }
    EXPECT_TRUE(says) << "message should say '" << phrases << "': " << r.err;
    EXPECT_FALSE(fs::exists(out));
    EXPECT_EQ(tmp.entries(), 0u) << "temporary files left behind";
  }
}

// Whatever the manifest's command, `info` and `decode` on the file fail
// cleanly too (or succeed): never a crash, never more than one line.
TEST(MalformedGltf, NoCommandCrashes) {
  Json m = manifest();
  for (const Json& c : m["cases"]) {
    const std::string file = dir() + "/" + c["file"].get<std::string>();
    SCOPED_TRACE(c["file"].get<std::string>());
    TempDir tmp;
    const std::string out = (tmp.path / "out.glb").string();
    for (std::string args : {"info " + file, "decode " + file + " -o " + out}) {
      CliRun r = run(args, tmp);
      EXPECT_TRUE(r.status == 0 || r.status == 1) << args << ": status " << r.status << " " << r.err;
      if (r.status == 1) {
        EXPECT_TRUE(one_error_line(r.err)) << args << ": " << r.err;
      }
      if (r.status != 0) {
        EXPECT_FALSE(fs::exists(out)) << args;
      }
      fs::remove(out);
      EXPECT_EQ(tmp.entries(), 0u) << args;
    }
  }
}

}  // namespace
}  // namespace dmc
