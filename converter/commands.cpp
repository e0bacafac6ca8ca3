#include "commands.h"

#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>

#include "dmc/dmc_encode.h"
#include "gltf/compare.h"
#include "gltf/document.h"
#include "gltf/encode_file.h"
#include "gltf/morph_file.h"

namespace dmc {
namespace cli {

namespace {

using Json = nlohmann::json;

int fail(const std::string& message) {
  std::fprintf(stderr, "dmc: error: %s\n", message.c_str());
  return 1;
}

const char* strategy_name(uint32_t s) {
  static const char* names[] = {"s0", "s1", "s2", "s3"};
  return s < 4 ? names[s] : "?";
}
const char* cost_name(uint32_t c) { return c == 0 ? "length" : "entropy"; }

uint64_t vertex_frames(const std::vector<gltf::MorphFrames>& frames) {
  uint64_t n = 0;
  for (const auto& f : frames) n += uint64_t(f.vertex_count) * (f.target_count + 1);
  return n;
}

}  // namespace

int run_encode(const EncodeArgs& a) {
  gltf::FileOptions fo;
  EncodeOptions& o = fo.codec;
  if (a.fixed) {
    o.mode = RateMode::kFixed;
    o.quant_bits = a.bits;
    o.basis_size = a.basis;
  } else {
    o.mode = RateMode::kErrorTarget;
    o.error_pct = a.error_pct;
    if (!(a.error_pct > 0)) return fail("--error must be a positive percentage");
  }
  o.strategy = uint8_t(a.strategy[1] - '0');
  o.cost = a.cost == "length" ? 0 : 1;
  o.predictor = a.predictor == "parallelogram" ? 0 : 1;
  o.basis_precision = a.basis_precision;
  o.rdo = a.rdo;
  o.threads = a.threads;
  fo.base = a.base == "raw" ? gltf::BaseMode::kRaw : gltf::BaseMode::kDraco;
  fo.draco_all = a.draco_all;
  fo.fallback = a.fallback;
  fo.sparse_animations = !a.keep_animations;
  fo.target_normals = a.target_normals == "keep"        ? gltf::TargetNormals::kKeep
                      : a.target_normals == "recompute" ? gltf::TargetNormals::kRecompute
                                                        : gltf::TargetNormals::kCompress;
  fo.normal_error_pct = a.normal_error;
  fo.draco.position_bits = a.draco_position_bits;
  if (!(a.normal_error > 0)) return fail("--normal-error must be a positive percentage");

  gltf::Document doc;
  Status st = gltf::load_document(a.input, &doc);
  if (!st.ok) return fail(st.message);
  uint64_t in_bytes = doc.file_bytes;
  gltf::EncodeReport report;
  st = gltf::encode_document(&doc, fo, &report);
  if (!st.ok) return fail(a.input + ": " + st.message);
  std::vector<uint8_t> bytes;
  bool glb = a.output.size() < 5 || a.output.substr(a.output.size() - 5) != ".gltf";
  st = gltf::serialise_document(doc, glb, &bytes);
  if (!st.ok) return fail(st.message);
  st = gltf::write_file_atomic(a.output, bytes);
  if (!st.ok) return fail(st.message);

  uint64_t vf = 0;
  for (const auto& p : report.primitives) vf += uint64_t(p.stats.vertex_count) * (p.stats.target_count + 1);
  double bpfv = vf ? 8.0 * double(bytes.size()) / double(vf) : 0.0;
  auto sections = [](const EncodeStats& s) {
    return Json{{"header", s.section_bytes[0]}, {"average", s.section_bytes[1]}, {"basis", s.section_bytes[2]},
                {"flags", s.section_bytes[3]}, {"residuals", s.section_bytes[4]}};
  };
  if (a.json) {
    Json j;
    j["input"] = a.input;
    j["output"] = a.output;
    j["input_bytes"] = in_bytes;
    j["bytes"] = bytes.size();
    j["bpfv"] = bpfv;
    j["primitives"] = Json::array();
    for (const auto& p : report.primitives) {
      const EncodeStats& s = p.stats;
      Json e = {{"mesh", p.mesh}, {"primitive", p.primitive}, {"draco_bytes", p.draco_bytes},
                {"draco_position_bits", p.draco_position_bits}};
      if (s.vertex_count) {
        e.update({{"vertices", s.vertex_count}, {"frames", s.target_count + 1}, {"basis_size", s.basis_size},
                  {"quant_bits", s.quant_bits}, {"quant_step", s.quant_step}, {"kg_error_pct", s.kg_error_pct},
                  {"max_error", s.max_error}, {"stream_bytes", s.stream_bytes}, {"section_bytes", sections(s)},
                  {"seconds", {{"pca", s.seconds_pca}, {"search", s.seconds_search}, {"final", s.seconds_final}}}});
      }
      for (const auto& x : p.extra)
        e["streams"][x.first] = {{"stream_bytes", x.second.stream_bytes}, {"kg_error_pct", x.second.kg_error_pct},
                                 {"basis_size", x.second.basis_size}};
      j["primitives"].push_back(e);
    }
    j["notes"] = report.notes;
    j["animation_bytes_saved"] = report.animation_bytes_saved;
    std::printf("%s\n", j.dump().c_str());
  } else if (!a.quiet) {
    for (const auto& p : report.primitives) {
      const EncodeStats& s = p.stats;
      if (!s.vertex_count) {
        std::printf("mesh %d primitive %d: base mesh Draco-compressed (%d-bit positions, %llu bytes)\n", p.mesh,
                    p.primitive, p.draco_position_bits, (unsigned long long)p.draco_bytes);
        continue;
      }
      std::printf("mesh %d primitive %d: %u vertices, %u frames, N=%u k=%.2f: KG error %.4f%%, "
                  "max error %.4g, stream %llu bytes",
                  p.mesh, p.primitive, s.vertex_count, s.target_count + 1, s.basis_size, s.quant_bits,
                  s.kg_error_pct, s.max_error, (unsigned long long)s.stream_bytes);
      if (p.draco_bytes)
        std::printf(", Draco base %llu bytes (%d-bit positions)", (unsigned long long)p.draco_bytes,
                    p.draco_position_bits);
      std::printf("\n");
    }
    for (const auto& n : report.notes) std::printf("note: %s\n", n.c_str());
    if (report.primitives.empty()) std::printf("note: no primitive has POSITION morph targets\n");
    std::printf("%s: %llu -> %llu bytes (%.1fx), %.3f bpfv\n", a.output.c_str(),
                (unsigned long long)in_bytes, (unsigned long long)bytes.size(),
                bytes.empty() ? 0.0 : double(in_bytes) / double(bytes.size()), bpfv);
  }
  return 0;
}

int run_decode(const DecodeArgs& a) {
  gltf::Document doc;
  Status st = gltf::load_document(a.input, &doc);
  if (!st.ok) return fail(st.message);
  st = gltf::decode_document(&doc);
  if (!st.ok) return fail(a.input + ": " + st.message);
  st = gltf::save_document(doc, a.output);
  if (!st.ok) return fail(st.message);
  return 0;
}

int run_compare(const CompareArgs& a) {
  gltf::Document orig, cand;
  Status st = gltf::load_document(a.original, &orig);
  if (!st.ok) return fail(st.message);
  st = gltf::load_document(a.candidate, &cand);
  if (!st.ok) return fail(st.message);
  std::vector<gltf::MorphFrames> fo, fc;
  st = gltf::extract_frames(orig, &fo);
  if (!st.ok) return fail(a.original + ": " + st.message);
  st = gltf::extract_frames(cand, &fc);
  if (!st.ok) return fail(a.candidate + ": " + st.message);
  gltf::Comparison c;
  st = gltf::compare_frames(fo, fc, &c);
  if (!st.ok) return fail(a.candidate + ": " + st.message);
  double bpfv = 8.0 * double(cand.file_bytes) / double(c.vertex_frames);
  if (a.json) {
    Json j = {{"vertices", c.vertices}, {"frames", c.frames}, {"bytes", cand.file_bytes},
              {"bpfv", bpfv}, {"kg_error_pct", c.error.kg_pct()}, {"max_error", c.error.max_error},
              {"primitives", c.primitives}, {"vertices_matched_by_trajectory", c.reordered}};
    std::printf("%s\n", j.dump().c_str());
  } else {
    std::printf("vertices %u, frames %u, %llu bytes, %.4f bpfv, KG error %.5f%%, max error %.6g%s\n", c.vertices,
                c.frames, (unsigned long long)cand.file_bytes, bpfv, c.error.kg_pct(), c.error.max_error,
                c.reordered ? " (vertices matched by trajectory)" : "");
  }
  return 0;
}

int run_info(const InfoArgs& a) {
  gltf::Document doc;
  Status st = gltf::load_document(a.file, &doc);
  if (!st.ok) return fail(st.message);
  std::vector<gltf::StreamRef> streams;
  st = gltf::find_streams(doc, &streams);
  if (!st.ok) return fail(a.file + ": " + st.message);
  Json list = Json::array();
  for (const auto& s : streams) {
    dmc_info info;
    const char* detail = nullptr;
    dmc_result r = dmc_read_info(s.data, s.size, nullptr, &info, &detail);
    if (r != DMC_OK)
      return fail(a.file + ": mesh " + std::to_string(s.mesh) + " primitive " +
                  std::to_string(s.primitive) + ": " + dmc_result_string(r) + ": " +
                  (detail ? detail : ""));
    Json sec = {{"header", info.section_bytes[DMC_SECTION_HEADER]},
                {"average", info.section_bytes[DMC_SECTION_AVERAGE]},
                {"basis", info.section_bytes[DMC_SECTION_BASIS]},
                {"flags", info.section_bytes[DMC_SECTION_FLAGS]},
                {"residuals", info.section_bytes[DMC_SECTION_RESIDUALS]}};
    list.push_back({{"mesh", s.mesh}, {"primitive", s.primitive}, {"semantic", s.semantic}, {"vertices", info.vertex_count},
                    {"frames", info.target_count + 1}, {"triangles", info.triangle_count},
                    {"basis_size", info.basis_size}, {"quant_bits", info.quant_bits},
                    {"strategy", strategy_name(info.strategy)}, {"cost", cost_name(info.cost)},
                    {"bitstream_version", std::to_string(info.bitstream_major) + "." +
                                              std::to_string(info.bitstream_minor)},
                    {"stream_bytes", s.size}, {"section_bytes", sec}});
  }
  if (a.json) {
    Json j = {{"file_bytes", doc.file_bytes}, {"primitives", list}};
    std::printf("%s\n", j.dump().c_str());
    return 0;
  }
  std::printf("%s: %llu bytes, %zu dmc stream(s)\n", a.file.c_str(), (unsigned long long)doc.file_bytes,
              streams.size());
  for (const Json& p : list) {
    const Json& sec = p["section_bytes"];
    std::printf("mesh %d primitive %d %s: V=%u F=%u N=%u k=%.2f %s/%s, %llu bytes: header %llu, "
                "average %llu, basis %llu, flags %llu, residuals %llu\n",
                p["mesh"].get<int>(), p["primitive"].get<int>(), p["semantic"].get<std::string>().c_str(),
                p["vertices"].get<unsigned>(),
                p["frames"].get<unsigned>(), p["basis_size"].get<unsigned>(),
                p["quant_bits"].get<double>(), p["strategy"].get<std::string>().c_str(),
                p["cost"].get<std::string>().c_str(), (unsigned long long)p["stream_bytes"].get<uint64_t>(),
                (unsigned long long)sec["header"].get<uint64_t>(),
                (unsigned long long)sec["average"].get<uint64_t>(),
                (unsigned long long)sec["basis"].get<uint64_t>(),
                (unsigned long long)sec["flags"].get<uint64_t>(),
                (unsigned long long)sec["residuals"].get<uint64_t>());
  }
  return 0;
}

}  // namespace cli
}  // namespace dmc
