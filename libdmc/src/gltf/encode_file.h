// Converting a whole glTF document: Draco for the base meshes of the
// compressed primitives, dmc streams for their targets, sparse storage for
// one-hot weight animations; everything else passes through untouched.
#pragma once

#include <string>
#include <vector>

#include "base_mesh.h"
#include "document.h"
#include "dmc/dmc_encode.h"

namespace dmc {
namespace gltf {

enum class BaseMode { kDraco, kRaw };
enum class TargetNormals { kCompress, kKeep, kRecompute };

struct FileOptions {
  EncodeOptions codec;
  BaseMode base = BaseMode::kDraco;
  bool draco_all = false;         // also Draco-compress primitives without targets
  bool fallback = false;          // keep float32 target data for other loaders
  bool sparse_animations = true;  // store weight tracks as sparse accessors
  // Compressed targets of a primitive share one data-less accessor whose
  // min/max bound them all, instead of one accessor each (unless fallback).
  bool compact_accessors = true;
  TargetNormals target_normals = TargetNormals::kCompress;
  double normal_error_pct = 1.0;  // error target of target NORMAL/TANGENT streams
  DracoSettings draco;            // position_bits 0: chosen from the error target
  double draco_step_scale = 1.0;  // scales the balanced Draco position step
  std::function<void(double)> progress;  // fraction of the document done
  // Long animations are split into streams of at most this many frames
  // (base included), each with its own basis (the paper's advice: 500).
  uint32_t max_chunk_frames = 500;
};

struct PrimitiveReport {
  int mesh = 0, primitive = 0;
  EncodeStats stats;               // POSITION targets
  uint64_t draco_bytes = 0;        // base mesh, when written with Draco here
  int draco_position_bits = 0;
  std::vector<std::pair<std::string, EncodeStats>> extra;  // NORMAL/TANGENT streams
  // Wall time: the plan on the raw base (Draco path), the Draco encode
  // (with its vertex-map probes), and the whole primitive; stats has the
  // final encode's own split.
  double seconds_plan_pca = 0, seconds_plan_search = 0, seconds_draco = 0, seconds_total = 0;
};

struct EncodeReport {
  std::vector<PrimitiveReport> primitives;
  std::vector<std::string> notes;  // what was left as is, kept or dropped, and why
  uint64_t animation_bytes_saved = 0;
};

Status encode_document(Document* doc, const FileOptions& options, EncodeReport* report);

}  // namespace gltf
}  // namespace dmc
