// fuzz_gltf: the GLB/glTF reader and the converter on small files.
//
// The input is a GLB or .gltf file (external files resolve against a
// directory that does not exist). It is parsed, its dmc streams described,
// its frames extracted, decoded to plain glTF and encoded with fast options
// (fixed k and N; which option set depends on a hash of the input); what
// the converter writes must parse again and show the same kind of content.
//
// Checked: failures are Status errors with a one-line message or
// exceptions of the JSON library (which the command line reports as
// "malformed input"), never crashes, sanitizer reports or huge allocations;
// files the converter writes load again, and when the input's frames could
// be read (or it decoded), the encoded file's can (it decodes).
#include <cstdint>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

#include "dmc/dmc_decode.h"
#include "fuzz_common.h"
#include "gltf/document.h"
#include "gltf/encode_file.h"
#include "gltf/morph_file.h"

using namespace dmc;
using namespace dmc::fuzz;

namespace {

const char* kNoDir = "/nonexistent-dmc-fuzz-dir";

bool one_line(const Status& st) {
  return st.ok || (!st.message.empty() && st.message.find('\n') == std::string::npos);
}

// The replay build checks stream CRCs; recompute them there so that both
// builds decode the same streams the same way.
void reseal_streams(gltf::Document* doc) {
#ifndef DMC_FUZZING_SKIP_CRC
  std::vector<gltf::StreamRef> streams;
  if (!gltf::find_streams(*doc, &streams).ok) return;
  for (const auto& s : streams) {
    if (s.size < kFixedHeaderBytes || std::memcmp(s.data, kMagic, 4) != 0) continue;
    std::vector<uint8_t> copy(s.data, s.data + s.size);
    seal_stream(copy);
    std::memcpy(const_cast<uint8_t*>(s.data), copy.data(), copy.size());
  }
#else
  (void)doc;
#endif
}

gltf::FileOptions options_for(uint32_t h) {
  gltf::FileOptions fo;
  fo.codec.mode = RateMode::kFixed;
  fo.codec.threads = 1;
  fo.codec.quant_bits = 3 + (h % 4);
  fo.codec.basis_size = 1 + (h >> 2) % 4;
  fo.codec.strategy = (h >> 4) & 3;
  fo.codec.predictor = (h >> 6) & 1;
  fo.base = (h >> 7) & 1 ? gltf::BaseMode::kDraco : gltf::BaseMode::kRaw;
  fo.fallback = ((h >> 8) & 3) == 0;
  fo.target_normals = ((h >> 10) & 3) == 1   ? gltf::TargetNormals::kKeep
                      : ((h >> 10) & 3) == 2 ? gltf::TargetNormals::kRecompute
                                             : gltf::TargetNormals::kCompress;
  fo.draco.encode_speed = 10;
  fo.draco.decode_speed = 10;
  return fo;
}

void run(const uint8_t* data, size_t size) {
  gltf::Document doc;
  Status st = gltf::parse_document(std::vector<uint8_t>(data, data + size), kNoDir, &doc);
  FUZZ_CHECK(one_line(st));
  if (!st.ok) return;
  reseal_streams(&doc);

  // What `dmc info` does.
  std::vector<gltf::StreamRef> streams;
  st = gltf::find_streams(doc, &streams);
  FUZZ_CHECK(one_line(st));
  for (const auto& s : streams) {
    dmc_info info;
    const char* detail = nullptr;
    std::vector<uint8_t> exact(s.data, s.data + s.size);
    dmc_result r = dmc_read_info(exact.empty() ? nullptr : exact.data(), exact.size(), nullptr, &info, &detail);
    FUZZ_CHECK(r == DMC_OK || detail != nullptr);
  }

  // What `dmc compare` reads.
  std::vector<gltf::MorphFrames> frames;
  st = gltf::extract_frames(doc, &frames);
  FUZZ_CHECK(one_line(st));
  const bool frames_ok = st.ok;

  // `dmc decode`: the plain file it writes loads again.
  bool decode_ok = false;
  {
    gltf::Document d = doc;
    st = gltf::decode_document(&d);
    FUZZ_CHECK(one_line(st));
    decode_ok = st.ok;
    if (st.ok) {
      std::vector<uint8_t> bytes;
      st = gltf::serialise_document(d, true, &bytes);
      FUZZ_CHECK(one_line(st));
      if (st.ok) {
        gltf::Document back;
        Status b = gltf::parse_document(bytes, kNoDir, &back);
        if (!b.ok) std::fprintf(stderr, "decoded file does not load: %s\n", b.message.c_str());
        FUZZ_CHECK(b.ok);
      }
    }
  }

  // `dmc encode` with fast options: the file it writes loads and decodes.
  uint32_t h = 2166136261u;
  for (size_t i = 0; i < size; ++i) h = (h ^ data[i]) * 16777619u;
  gltf::Document e = doc;
  gltf::EncodeReport report;
  st = gltf::encode_document(&e, options_for(h), &report);
  FUZZ_CHECK(one_line(st));
  if (!st.ok) return;
  std::vector<uint8_t> bytes;
  st = gltf::serialise_document(e, true, &bytes);
  FUZZ_CHECK(one_line(st));
  if (!st.ok) return;
  gltf::Document back;
  Status b = gltf::parse_document(bytes, kNoDir, &back);
  if (!b.ok) std::fprintf(stderr, "encoded file does not load: %s\n", b.message.c_str());
  FUZZ_CHECK(b.ok);
  // What worked on the input works on the output (primitives the converter
  // leaves as they are may stay broken).
  std::vector<gltf::MorphFrames> f2;
  b = gltf::extract_frames(back, &f2);
  if (frames_ok && !b.ok) std::fprintf(stderr, "encoded file has no frames: %s\n", b.message.c_str());
  FUZZ_CHECK(!frames_ok || b.ok);
  b = gltf::decode_document(&back);
  if (decode_ok && !b.ok) std::fprintf(stderr, "encoded file does not decode: %s\n", b.message.c_str());
  FUZZ_CHECK(!decode_ok || b.ok);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > (1u << 17)) return 0;
  try {
    run(data, size);
  } catch (const std::bad_alloc&) {
    // A small file must not make the converter allocate that much.
    FUZZ_CHECK(!"allocation failure");
  } catch (const std::length_error&) {
    FUZZ_CHECK(!"length error");
  } catch (const std::exception&) {
    // nlohmann::json type and range errors: the command line reports them as
    // "dmc: error: malformed input: ..." and exits 1.
  }
  return 0;
}
