// File helpers shared by the glTF-level tests: a temporary directory that
// removes itself, one encode of a file with given options, and a run of the
// dmc command.
#pragma once

#include <stdio.h>
#include <stdlib.h>
#include <sys/wait.h>

#include <filesystem>
#include <iterator>
#include <string>

#include "gltf/document.h"
#include "gltf/encode_file.h"

namespace dmc {
namespace test {

struct TempDir {
  std::filesystem::path path;
  TempDir() {
    char tmpl[] = "/tmp/dmc_test_XXXXXX";
    path = mkdtemp(tmpl);
  }
  ~TempDir() { std::filesystem::remove_all(path); }
  std::string file(const char* name) const { return (path / name).string(); }
  size_t entries() const {
    return size_t(std::distance(std::filesystem::directory_iterator(path), std::filesystem::directory_iterator()));
  }
};

#ifdef DMC_CLI
// Runs the dmc command with |args| (stderr dropped); its exit code, and its
// standard output in |out|.
inline int run(const std::string& args, std::string* out = nullptr) {
  std::string cmd = std::string(DMC_CLI) + " " + args + " 2>/dev/null";
  FILE* p = popen(cmd.c_str(), "r");
  std::string text;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) text.append(buf, n);
  int status = pclose(p);
  if (out) *out = text;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}
#endif

// Loads |in|, encodes it with |o| and saves the result as |out|.
inline Status encode_file(const std::string& in, const std::string& out, const gltf::FileOptions& o,
                          gltf::EncodeReport* report) {
  gltf::Document doc;
  Status st = gltf::load_document(in, &doc);
  if (!st.ok) return st;
  st = gltf::encode_document(&doc, o, report);
  if (!st.ok) return st;
  return gltf::save_document(doc, out);
}

}  // namespace test
}  // namespace dmc
