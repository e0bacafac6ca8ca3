// Converting a whole glTF document: Draco for the base meshes of the
// compressed primitives, dmc streams for their targets, sparse storage for
// one-hot weight animations; everything else passes through untouched.
#pragma once

#include <string>
#include <vector>

#include "base_mesh.h"
#include "document.h"
#include "dmc/dmc_encode.h"
#include "morph_kind.h"

namespace dmc {
namespace gltf {

enum class BaseMode { kDraco, kRaw };
enum class TargetNormals { kCompress, kKeep, kRecompute };
enum class Representation { kAuto, kPca, kPerTarget };

struct FileOptions {
  EncodeOptions codec;
  BaseMode base = BaseMode::kDraco;
  // Also Draco-compress primitives without targets (those that arrive
  // compressed, with Draco or meshopt, keep their data).
  bool draco_all = true;
  bool fallback = false;          // keep float32 target data for other loaders
  bool sparse_animations = true;  // store weight tracks as sparse accessors
  // Constant tracks to one key, rotations as 16-bit integers, other values
  // to 16 significant bits (animation_coder.h).
  bool compact_animations = true;
  // Compressed targets of a primitive share one data-less accessor whose
  // min/max bound them all, instead of one accessor each (unless fallback).
  bool compact_accessors = true;
  TargetNormals target_normals = TargetNormals::kCompress;
  double normal_error_pct = 1.0;  // error target of target NORMAL/TANGENT streams
  DracoSettings draco;            // position_bits 0: chosen from the error target
  double draco_step_scale = 1.0;  // scales the balanced Draco position step
  // Blendshape primitives (targets mixed by weights or driven by code):
  // every target's displacement within this percentage of the target's own
  // largest displacement, so that small targets keep their shape. 0: off.
  double target_error_pct = 1.0;
  // Every vertex of every target (at weight 1, base included) within this
  // distance of its original position, in POSITION units. 0: no bound.
  double max_error = 0;
  // How POSITION targets under bounds are coded: one stream with PCA across
  // the targets, one stream per target, or (kAuto) for blendshapes both,
  // keeping the smaller.
  Representation representation = Representation::kAuto;
  std::function<void(double)> progress;  // fraction of the document done
  // Long animations are split into streams of at most this many frames
  // (base included), each with its own basis (the paper's advice: 500).
  uint32_t max_chunk_frames = 500;
};

struct PrimitiveReport {
  int mesh = 0, primitive = 0;
  EncodeStats stats;               // POSITION targets
  MorphKind kind = MorphKind::kFrameSequence;
  // "pca": one stream (trajectory PCA over all targets, or chunks of
  // consecutive targets); "per-target": one stream per target.
  std::string representation;
  double base_max_error = 0;         // Draco's error on the base positions
  std::vector<double> target_bound;  // per target, what the encoder guaranteed (empty: KG mode)
  // Per target: largest vertex error of the frame (base + target, as
  // loaders show it at weight 1), of the displacement alone, and the
  // target's largest displacement.
  std::vector<double> target_error, displacement_error, target_extent;
  std::vector<std::string> target_names;  // mesh.extras.targetNames, where given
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
