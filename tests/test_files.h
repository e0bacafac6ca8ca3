// File helpers shared by the glTF-level tests: a temporary directory that
// removes itself, and one encode of a file with given options.
#pragma once

#include <stdlib.h>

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
