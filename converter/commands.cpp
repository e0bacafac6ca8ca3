#include "commands.h"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <cstdio>
#include <map>
#include <mutex>
#include <set>
#include <thread>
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


}  // namespace

namespace {

// A percentage line on the terminal for work that takes more than a second;
// silent when stderr is not a terminal or when asked to be quiet.
class ProgressLine {
 public:
  explicit ProgressLine(bool enabled) : enabled_(enabled && isatty(2)), start_(Clock::now()) {}
  ~ProgressLine() { finish(); }
  void update(const std::string& label, double fraction) {
    if (!enabled_) return;
    std::lock_guard<std::mutex> lock(mu_);
    auto now = Clock::now();
    if (now - start_ < std::chrono::seconds(1) || now - last_ < std::chrono::milliseconds(100)) return;
    last_ = now;
    std::fprintf(stderr, "\r%s %3d%%  ", label.c_str(), int(std::min(1.0, std::max(0.0, fraction)) * 100));
    std::fflush(stderr);
    shown_ = true;
  }
  void finish() {
    std::lock_guard<std::mutex> lock(mu_);
    if (shown_) std::fprintf(stderr, "\r\033[K");
    shown_ = false;
  }

 private:
  using Clock = std::chrono::steady_clock;
  bool enabled_, shown_ = false;
  Clock::time_point start_, last_;
  std::mutex mu_;
};

struct FileResult {
  std::string input, output;
  Status status;
  uint64_t in_bytes = 0, out_bytes = 0;
  double bpfv = 0;
  gltf::EncodeReport report;
};

FileResult encode_file(const std::string& input, const std::string& output, gltf::FileOptions fo) {
  FileResult r;
  r.input = input;
  r.output = output;
  gltf::Document doc;
  r.status = gltf::load_document(input, &doc);
  if (!r.status.ok) return r;
  r.in_bytes = doc.file_bytes;
  r.status = gltf::encode_document(&doc, fo, &r.report);
  if (!r.status.ok) {
    r.status.message = input + ": " + r.status.message;
    return r;
  }
  std::vector<uint8_t> bytes;
  bool glb = output.size() < 5 || output.substr(output.size() - 5) != ".gltf";
  r.status = gltf::serialise_document(doc, glb, &bytes);
  if (r.status.ok) r.status = gltf::write_file_atomic(output, bytes);
  r.out_bytes = bytes.size();
  uint64_t vf = 0;
  for (const auto& p : r.report.primitives) vf += uint64_t(p.stats.vertex_count) * (p.stats.target_count + 1);
  r.bpfv = vf ? 8.0 * double(bytes.size()) / double(vf) : 0.0;
  return r;
}

// The report's notes and the one the command adds, for text and JSON alike.
std::vector<std::string> notes_of(const FileResult& r) {
  std::vector<std::string> notes = r.report.notes;
  if (r.report.primitives.empty()) notes.push_back("no primitive has POSITION morph targets");
  return notes;
}

Json result_json(const FileResult& r) {
  auto sections = [](const EncodeStats& s) {
    return Json{{"header", s.section_bytes[0]}, {"average", s.section_bytes[1]}, {"basis", s.section_bytes[2]},
                {"flags", s.section_bytes[3]}, {"residuals", s.section_bytes[4]}};
  };
  Json j = {{"input", r.input}, {"output", r.output}};
  if (!r.status.ok) {
    j["error"] = r.status.message;
    return j;
  }
  j["input_bytes"] = r.in_bytes;
  j["bytes"] = r.out_bytes;
  j["bpfv"] = r.bpfv;
  j["primitives"] = Json::array();
  for (const auto& p : r.report.primitives) {
    const EncodeStats& s = p.stats;
    Json e = {{"mesh", p.mesh}, {"primitive", p.primitive}, {"draco_bytes", p.draco_bytes},
              {"draco_position_bits", p.draco_position_bits}};
    if (s.vertex_count) {
      e.update({{"vertices", s.vertex_count}, {"frames", s.target_count + 1}, {"basis_size", s.basis_size},
                {"quant_bits", s.quant_bits}, {"quant_step", s.quant_step}, {"kg_error_pct", s.kg_error_pct},
                {"max_error", s.max_error}, {"stream_bytes", s.stream_bytes}, {"section_bytes", sections(s)},
                {"exact_encodes", s.exact_encodes}, {"chunks", s.chunks},
                {"seconds",
                 {{"plan_pca", p.seconds_plan_pca}, {"plan_search", p.seconds_plan_search}, {"draco", p.seconds_draco},
                  {"pca", s.seconds_pca}, {"search", s.seconds_search}, {"final", s.seconds_final},
                  {"total", p.seconds_total}}}});
    }
    if (!p.target_extent.empty()) {
      e["kind"] = gltf::morph_kind_name(p.kind);
      e["representation"] = p.representation;
      e["base_max_error"] = p.base_max_error;
      e["max_error"] = p.base_max_error;
      Json targets = Json::array();
      for (size_t t = 0; t < p.target_extent.size(); ++t) {
        Json x = {{"index", t}, {"extent", p.target_extent[t]}, {"max_error", p.target_error[t]},
                  {"displacement_error", p.displacement_error[t]}};
        x["relative_error"] = p.target_extent[t] > 0 ? Json(p.displacement_error[t] / p.target_extent[t]) : Json();
        if (t < p.target_names.size()) x["name"] = p.target_names[t];
        if (t < p.target_bound.size()) x["bound"] = p.target_bound[t];
        e["max_error"] = std::max(e["max_error"].get<double>(), p.target_error[t]);
        targets.push_back(x);
      }
      e["targets"] = targets;
    }
    for (const auto& x : p.extra)
      e["streams"][x.first] = {{"stream_bytes", x.second.stream_bytes}, {"kg_error_pct", x.second.kg_error_pct},
                               {"basis_size", x.second.basis_size}};
    j["primitives"].push_back(e);
  }
  j["notes"] = notes_of(r);
  j["animation_bytes_saved"] = r.report.animation_bytes_saved;
  return j;
}

// The largest vertex error of any frame loaders show at weight 1 (or the
// base's, where that is larger).
double worst_frame_error(const gltf::PrimitiveReport& p) {
  double m = p.base_max_error;
  for (double e : p.target_error) m = std::max(m, e);
  return p.target_error.empty() ? p.stats.max_error : m;
}

// The target whose displacement error is largest against its own motion
// (-1 if none moves).
int worst_target(const gltf::PrimitiveReport& p) {
  int w = -1;
  double worst = -1;
  for (size_t t = 0; t < p.target_extent.size(); ++t)
    if (p.target_extent[t] > 0 && p.displacement_error[t] / p.target_extent[t] > worst) {
      worst = p.displacement_error[t] / p.target_extent[t];
      w = int(t);
    }
  return w;
}

std::string target_label(const gltf::PrimitiveReport& p, int t) {
  if (size_t(t) < p.target_names.size() && !p.target_names[size_t(t)].empty())
    return "'" + p.target_names[size_t(t)] + "'";
  return std::to_string(t);
}

void print_result(const FileResult& r) {
  for (const auto& p : r.report.primitives) {
    const EncodeStats& s = p.stats;
    if (!s.vertex_count) {
      std::printf("mesh %d primitive %d: base mesh Draco-compressed (%d-bit positions, %llu bytes)\n", p.mesh,
                  p.primitive, p.draco_position_bits, (unsigned long long)p.draco_bytes);
      continue;
    }
    std::printf("mesh %d primitive %d: %s, %u vertices, %u targets, ", p.mesh, p.primitive,
                gltf::morph_kind_name(p.kind), s.vertex_count, s.target_count);
    if (p.representation == "per-target") std::printf("one stream per target");
    else std::printf("N=%u k=%.2f", s.basis_size, s.quant_bits);
    std::printf(": KG error %.4f%%, max error %.4g", s.kg_error_pct, worst_frame_error(p));
    int w = p.kind == gltf::MorphKind::kBlendshapes ? worst_target(p) : -1;
    if (w >= 0)
      std::printf(", worst target %s %.3g%% of its motion", target_label(p, w).c_str(),
                  100 * p.displacement_error[size_t(w)] / p.target_extent[size_t(w)]);
    std::printf(", stream %llu bytes", (unsigned long long)s.stream_bytes);
    if (p.draco_bytes)
      std::printf(", Draco base %llu bytes (%d-bit positions)", (unsigned long long)p.draco_bytes,
                  p.draco_position_bits);
    std::printf("\n");
  }
  for (const auto& n : notes_of(r)) std::printf("note: %s\n", n.c_str());
  std::printf("%s: %llu -> %llu bytes (%.1fx), %.3f bpfv\n", r.output.c_str(), (unsigned long long)r.in_bytes,
              (unsigned long long)r.out_bytes, r.out_bytes ? double(r.in_bytes) / double(r.out_bytes) : 0.0, r.bpfv);
}

std::string output_in_dir(const std::string& dir, const std::string& input) {
  size_t slash = input.find_last_of('/');
  std::string name = slash == std::string::npos ? input : input.substr(slash + 1);
  size_t dot = name.find_last_of('.');
  if (dot != std::string::npos) name = name.substr(0, dot);
  return (dir.empty() || dir.back() == '/' ? dir : dir + "/") + name + ".glb";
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
  o.choose_basis_precision = !(a.basis_precision > 0);
  if (a.basis_precision > 0) o.basis_precision = a.basis_precision;
  o.rdo = a.rdo;
  fo.base = a.base == "raw" ? gltf::BaseMode::kRaw : gltf::BaseMode::kDraco;
  fo.draco_all = a.draco_all;
  fo.max_error = a.max_error;
  fo.target_error_pct = a.target_error;
  fo.representation = a.representation == "pca"          ? gltf::Representation::kPca
                      : a.representation == "per-target" ? gltf::Representation::kPerTarget
                                                         : gltf::Representation::kAuto;
  fo.fallback = a.fallback;
  fo.sparse_animations = !a.keep_animations;
  fo.compact_animations = !a.keep_animations;
  fo.target_normals = a.target_normals == "keep"        ? gltf::TargetNormals::kKeep
                      : a.target_normals == "recompute" ? gltf::TargetNormals::kRecompute
                                                        : gltf::TargetNormals::kCompress;
  fo.normal_error_pct = a.normal_error;
  fo.draco.position_bits = a.draco_position_bits;
  fo.draco.weight_bits = a.weight_bits;
  if (!(a.normal_error > 0)) return fail("--normal-error must be a positive percentage");

  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  const size_t files = a.inputs.size();
  const unsigned workers = unsigned(std::min<size_t>(files, a.threads > 0 ? size_t(a.threads) : cores));
  o.threads = a.threads > 0 ? std::max(1, a.threads / int(workers)) : std::max(1, int(cores / workers));
  if (!a.out_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(a.out_dir, ec);
    if (!std::filesystem::is_directory(a.out_dir)) return fail("--out-dir " + a.out_dir + " is not a directory and cannot be created");
  }

  ProgressLine progress(!a.quiet && !a.json);
  std::mutex mu;
  std::vector<FileResult> results(files);
  std::vector<double> fraction(files, 0.0);
  size_t next = 0, finished = 0;
  auto worker = [&] {
    for (;;) {
      size_t i;
      {
        std::lock_guard<std::mutex> lock(mu);
        if (next >= files) return;
        i = next++;
      }
      gltf::FileOptions mine = fo;
      mine.progress = [&, i](double f) {
        double total;
        {
          std::lock_guard<std::mutex> lock(mu);
          fraction[i] = f;
          total = 0;
          for (double x : fraction) total += x;
        }
        progress.update(files == 1 ? "encoding " + a.inputs[0]
                                   : "encoding " + std::to_string(finished) + "/" + std::to_string(files) + " files",
                        total / double(files));
      };
      std::string out = a.out_dir.empty() ? a.output : output_in_dir(a.out_dir, a.inputs[i]);
      FileResult r;
      try {
        if (out == a.inputs[i]) {
          r.input = a.inputs[i];
          r.output = out;
          r.status = Status::Error(a.inputs[i] + ": the output would overwrite the input");
        } else {
          r = encode_file(a.inputs[i], out, mine);
        }
      } catch (const std::exception& ex) {  // a JSON value of the wrong type: main's handler is not on this thread
        r.input = a.inputs[i];
        r.output = out;
        r.status = Status::Error(a.inputs[i] + ": malformed input: " + ex.what());
      }
      std::lock_guard<std::mutex> lock(mu);
      fraction[i] = 1.0;
      ++finished;
      results[i] = std::move(r);
    }
  };
  std::vector<std::thread> pool;
  for (unsigned w = 0; w < workers; ++w) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  progress.finish();

  int failed = 0;
  for (const FileResult& r : results)
    if (!r.status.ok) {
      ++failed;
      std::fprintf(stderr, "dmc: error: %s\n", r.status.message.c_str());
    }
  if (a.json) {
    if (files == 1 && a.out_dir.empty()) {
      if (results[0].status.ok) std::printf("%s\n", result_json(results[0]).dump().c_str());
    } else {
      Json all = Json::array();
      for (const FileResult& r : results) all.push_back(result_json(r));
      std::printf("%s\n", all.dump().c_str());
    }
  } else if (!a.quiet) {
    for (const FileResult& r : results)
      if (r.status.ok) print_result(r);
    if (files > 1) std::printf("%zu of %zu files converted\n", files - size_t(failed), files);
  }
  return failed ? 1 : 0;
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

namespace {

std::string target_label(const gltf::TargetError& t) {
  return t.name.empty() ? "target " + std::to_string(t.index) : "target " + std::to_string(t.index) + " '" + t.name + "'";
}

Json null_if_nan(double x) { return std::isfinite(x) ? Json(x) : Json(); }

Json target_json(const gltf::TargetError& t) {
  Json j = {{"index", t.index}, {"rms", t.rms}, {"max", t.max}, {"max_relative", null_if_nan(t.max_relative())},
            {"max_frame", t.max_frame}, {"max_displacement", t.max_displacement}};
  j["name"] = t.name.empty() ? Json() : Json(t.name);
  return j;
}

Json primitive_json(const gltf::PrimitiveComparison& p) {
  Json targets = Json::array();
  for (const auto& t : p.targets) targets.push_back(target_json(t));
  Json j = {{"mesh", p.mesh}, {"primitive", p.primitive}, {"candidate_mesh", p.candidate_mesh},
            {"candidate_primitive", p.candidate_primitive}, {"vertices", p.vertices}, {"frames", p.frames},
            {"kg_error_pct", p.error.kg_pct()}, {"max_error", p.error.max_error},
            {"base_max_error", p.base_max_error}, {"vertices_matched_by_trajectory", p.reordered},
            {"targets", targets}};
  j["name"] = p.name.empty() ? Json() : Json(p.name);
  return j;
}

Json worst_json(const gltf::Comparison& c) {
  int w = c.worst_primitive();
  if (w < 0) return Json();
  const gltf::PrimitiveComparison& p = c.per_primitive[size_t(w)];
  const gltf::TargetError& t = p.targets[size_t(p.worst_target())];
  Json j = {{"mesh", p.mesh}, {"primitive", p.primitive}, {"index", t.index}, {"max", t.max},
            {"max_relative", t.max_relative()}};
  j["name"] = t.name.empty() ? Json() : Json(t.name);
  return j;
}

}  // namespace

int run_compare(const CompareArgs& a) {
  gltf::Document orig, cand;
  Status st = gltf::load_document(a.original, &orig);
  if (!st.ok) return fail(st.message);
  st = gltf::load_document(a.candidate, &cand);
  if (!st.ok) return fail(st.message);
  gltf::Comparison c;
  st = gltf::compare_documents(orig, cand, &c);
  if (!st.ok) return fail(a.candidate + ": " + st.message);
  double bpfv = 8.0 * double(cand.file_bytes) / double(c.vertex_frames);
  if (a.json) {
    Json prims = Json::array();
    for (const auto& p : c.per_primitive) prims.push_back(primitive_json(p));
    Json j = {{"vertices", c.vertices}, {"frames", c.frames}, {"bytes", cand.file_bytes},
              {"bpfv", bpfv}, {"kg_error_pct", c.error.kg_pct()}, {"max_error", c.error.max_error},
              {"base_max_error", c.base_max_error}, {"worst_target", worst_json(c)},
              {"primitives", c.primitives}, {"compared", prims}, {"vertices_matched_by_trajectory", c.reordered}};
    std::printf("%s\n", j.dump().c_str());
    return 0;
  }
  std::printf("vertices %u, frames %u, %llu bytes, %.4f bpfv, KG error %.5f%%, max error %.6g%s\n", c.vertices,
              c.frames, (unsigned long long)cand.file_bytes, bpfv, c.error.kg_pct(), c.error.max_error,
              c.reordered ? " (vertices matched by trajectory)" : "");
  int w = c.worst_primitive();
  if (w >= 0) {
    const gltf::PrimitiveComparison& p = c.per_primitive[size_t(w)];
    const gltf::TargetError& t = p.targets[size_t(p.worst_target())];
    std::printf("worst target: mesh %d primitive %d %s: max error %.6g, %.3g%% of its largest displacement %.6g\n",
                p.mesh, p.primitive, target_label(t).c_str(), t.max, 100 * t.max_relative(), t.max_displacement);
  }
  return 0;
}

// Where a file's bytes go: JSON, Draco buffers, dmc streams by section and
// the rest (other binary data and GLB framing). A .gltf's JSON holds any
// embedded buffers itself, so "other" is left out there.
Json file_breakdown(const gltf::Document& doc, const std::vector<gltf::StreamRef>& streams, const Json& prims) {
  std::set<int64_t> draco_views;
  gltf::for_each_primitive(doc.json, [&](int, int, const Json& prim) {
    const Json& d = gltf::member(gltf::member(prim, "extensions"), gltf::kDraco);
    if (d.is_object() && d.value("bufferView", Json()).is_number_integer()) draco_views.insert(d["bufferView"].get<int64_t>());
    return Status::Ok();
  });
  uint64_t draco = 0, dmc = 0;
  const Json& views = gltf::member(doc.json, "bufferViews");
  for (int64_t v : draco_views)
    if (v >= 0 && size_t(v) < views.size() && views[size_t(v)].is_object())
      draco += views[size_t(v)].value("byteLength", uint64_t(0));
  for (const auto& s : streams) dmc += s.size;
  Json sections = {{"header", 0}, {"average", 0}, {"basis", 0}, {"flags", 0}, {"residuals", 0}};
  for (const Json& p : prims)
    for (auto it = sections.begin(); it != sections.end(); ++it) *it = it->get<uint64_t>() + p["section_bytes"][it.key()].get<uint64_t>();
  Json j = {{"json", doc.json_bytes}, {"draco", draco}, {"dmc", dmc}, {"dmc_sections", sections}};
  uint64_t known = doc.json_bytes + draco + dmc;
  if (doc.from_glb && known <= doc.file_bytes) j["other"] = doc.file_bytes - known;
  return j;
}

// What the encoder chose for each primitive's attribute: trajectory PCA
// over all its targets (in one stream, or chunks of consecutive targets),
// or one stream per target.
Json representations(const Json& streams) {
  Json out = Json::array();
  for (const Json& s : streams) {
    if (s["chunk"].get<unsigned>() == 0)
      out.push_back({{"mesh", s["mesh"]}, {"primitive", s["primitive"]}, {"semantic", s["semantic"]},
                     {"streams", 0}, {"targets", 0}, {"representation", "pca"}});
    Json& r = out.back();
    r["streams"] = r["streams"].get<unsigned>() + 1;
    r["targets"] = r["targets"].get<unsigned>() + s["frames"].get<unsigned>() - 1;
  }
  for (Json& r : out)
    if (r["streams"].get<unsigned>() > 1 && r["streams"] == r["targets"]) r["representation"] = "per-target";
  return out;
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
    list.push_back({{"mesh", s.mesh}, {"primitive", s.primitive}, {"semantic", s.semantic}, {"chunk", s.chunk}, {"vertices", info.vertex_count},
                    {"frames", info.target_count + 1}, {"triangles", info.triangle_count},
                    {"basis_size", info.basis_size}, {"quant_bits", info.quant_bits},
                    {"strategy", strategy_name(info.strategy)}, {"cost", cost_name(info.cost)},
                    {"bitstream_version", std::to_string(info.bitstream_major) + "." +
                                              std::to_string(info.bitstream_minor)},
                    {"stream_bytes", s.size}, {"section_bytes", sec}});
  }
  Json parts = file_breakdown(doc, streams, list);
  Json reps = representations(list);
  if (a.json) {
    Json j = {{"file_bytes", doc.file_bytes}, {"file_sections", parts}, {"primitives", list},
              {"representations", reps}};
    std::printf("%s\n", j.dump().c_str());
    return 0;
  }
  std::printf("%s: %llu bytes, %zu dmc stream(s)\n", a.file.c_str(), (unsigned long long)doc.file_bytes,
              streams.size());
  const Json& ds = parts["dmc_sections"];
  std::printf("  JSON %llu, Draco %llu, dmc %llu (average %llu, basis %llu, flags %llu, residuals %llu, headers %llu)",
              (unsigned long long)parts["json"].get<uint64_t>(), (unsigned long long)parts["draco"].get<uint64_t>(),
              (unsigned long long)parts["dmc"].get<uint64_t>(), (unsigned long long)ds["average"].get<uint64_t>(),
              (unsigned long long)ds["basis"].get<uint64_t>(), (unsigned long long)ds["flags"].get<uint64_t>(),
              (unsigned long long)ds["residuals"].get<uint64_t>(), (unsigned long long)ds["header"].get<uint64_t>());
  if (parts.contains("other")) std::printf(", other binary and GLB framing %llu", (unsigned long long)parts["other"].get<uint64_t>());
  std::printf("\n");
  for (const Json& r : reps)
    std::printf("mesh %d primitive %d %s: %u targets, %s\n", r["mesh"].get<int>(), r["primitive"].get<int>(),
                r["semantic"].get<std::string>().c_str(), r["targets"].get<unsigned>(),
                r["representation"] == "per-target" ? "one stream per target"
                : r["streams"].get<unsigned>() == 1 ? "trajectory PCA, one stream"
                                                    : ("trajectory PCA in " + std::to_string(r["streams"].get<unsigned>()) +
                                                       " chunks").c_str());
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
