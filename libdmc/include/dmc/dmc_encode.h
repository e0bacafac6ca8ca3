// dmc encoder: one mesh primitive's morph-target animation into a dmc stream.
// C++17; the decoder (dmc_decode.h) does not need this header.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "dmc/dmc_decode.h"

namespace dmc {

struct Status {
  bool ok = true;
  std::string message;
  static Status Ok() { return {}; }
  static Status Error(std::string m) { return {false, std::move(m)}; }
};

// One primitive: V vertices, a triangle list and T >= 1 targets. Frames are
// the base and base + target k, so F = T + 1.
struct MorphPrimitive {
  uint32_t vertex_count = 0;
  std::vector<uint32_t> indices;  // 3 per triangle
  std::vector<float> base;        // V x 3, the original base positions
  std::vector<float> targets;     // T x V x 3, displacements from base
  // The base a loader will see (for example after Draco); empty means
  // exactly |base|. Targets are coded relative to this base, and its error
  // counts toward the error of frame 0.
  std::vector<float> decoded_base;
  // The positions the decoder is given for geometry-guided prediction; empty
  // means the decoded base (right for POSITION targets; NORMAL targets use
  // the mesh's positions here and its normals as base).
  std::vector<float> predictor_positions;
  // Code the targets as given instead of relative to decoded_base. The
  // base's quantisation offset then stays in every frame as error: a
  // per-vertex constant of noise costs the stream more to remove than the
  // base bits it saves (spec section 14, "base offset").
  bool keep_displacements = false;

  uint32_t target_count() const {
    return vertex_count ? uint32_t(targets.size() / (3 * size_t(vertex_count))) : 0;
  }
};

// kErrorTarget: the KG error (Eq. 16) of all frames at most error_pct.
// kFixed: the given N and k. kMaxError: every vertex of target t within
// max_error[t] (Euclidean distance, model units) of its original position in
// that frame; one value bounds every target.
enum class RateMode { kErrorTarget, kFixed, kMaxError };

// The PCA and the rate choice of one encode, reusable by a second encode of
// the same animation whose base differs only by a little quantisation (the
// Draco path encodes once to choose Draco's precision, then for real).
struct EncodePlan;

// Above this many target floats (T x V x 3, 256 MB) the encoders price no
// alternatives (basis steps here; Draco precisions and the two ways of
// coding a frame sequence's targets in the glTF layer): at 3 x 10^8 floats
// (10^6 vertices, 100 frames) the pricing doubled the encode time and added
// a gigabyte, for the 1 to 4 % it may save.
constexpr size_t kPricedFloats = size_t(1) << 26;

struct EncodeOptions {
  RateMode mode = RateMode::kErrorTarget;
  double error_pct = 0.05;   // KG error target (Eq. 16), percent
  double quant_bits = 6.0;   // k of Q = E(l) / 2^k, for kFixed
  uint32_t basis_size = 16;  // N, for kFixed
  std::vector<double> max_error;  // per target (or one for all), for kMaxError
  uint8_t strategy = 2;      // 0..3: S0..S3
  uint8_t cost = 1;          // 0: K_l, 1: K_e
  uint8_t predictor = 1;     // 0: parallelogram, 1: geometry-guided (uses the base)
  // Scale of the basis and average quantisation steps relative to the
  // rate-distortion balance point (1 = equal slopes).
  double basis_precision = 1.0;
  // With an error target, also price coarser basis steps (1.5 and 2.25
  // times) at the chosen N and keep the cheapest (up to kPricedFloats).
  bool choose_basis_precision = true;
  // Strength of rate-distortion optimised quantisation of the features
  // (0: plain rounding; 1: the high-rate balance of bits and error).
  double rdo = 1.0;
  // Subtract the average trajectory before the PCA (the paper's way). Off,
  // a vertex that no target moves decodes to exact zeros in every target
  // (blendshapes: their zero regions can then be stored sparse).
  bool centre = true;
  int threads = 0;  // 0: all cores
  // Run the rate search only and report its choice (no stream is written).
  bool plan_only = false;
  // With plan_only: for each squared base error (summed over one frame's
  // vertices, kept in every frame), the estimated stream bits that the
  // error target leaves, in EncodeStats::plan_bits (infinity: unreachable).
  std::vector<double> plan_base_errors;
  // Start from this plan instead of a fresh PCA and search (same V and T).
  std::shared_ptr<const EncodePlan> reuse_plan;
  // Called from the encoding thread with the fraction done, 0 to 1.
  std::function<void(double)> progress;
};

struct EncodeStats {
  uint32_t vertex_count = 0, target_count = 0, basis_size = 0;
  double quant_bits = 0;
  double quant_step = 0;    // Q = E(l) / 2^k in model units
  double kg_error_pct = 0;  // error the decoder delivers, every frame incl. base
  double max_error = 0;     // largest vertex distance over all frames
  std::vector<double> target_max_error;  // largest vertex distance in each target's frame
  uint64_t section_bytes[DMC_SECTION_COUNT] = {0, 0, 0, 0, 0};
  uint64_t stream_bytes = 0;
  double seconds_pca = 0, seconds_search = 0, seconds_final = 0;
  uint32_t candidates_tried = 0, exact_encodes = 0;
  uint32_t chunks = 1;  // streams the targets were split into (glTF layer)
  std::shared_ptr<const EncodePlan> plan;  // for EncodeOptions::reuse_plan
  std::vector<double> plan_bits;           // for EncodeOptions::plan_base_errors
};

// Encodes |prim|. On success |stream| holds a complete dmc stream that
// dmc_decode reproduces exactly as |stats| describes.
Status encode_morph(const MorphPrimitive& prim, const EncodeOptions& options,
                    std::vector<uint8_t>* stream, EncodeStats* stats);

// Error between the original frames (base, base + targets) and decoded ones
// (decoded_base, decoded_base + decoded_targets), every frame included.
struct FrameError {
  double err_sq = 0;     // ||B - B_decoded||_F^2
  double energy_sq = 0;  // ||B - B~||_F^2, B~ the per-frame, per-axis means
  double max_error = 0;  // largest vertex distance
  // KG error (paper Eq. 16) in percent.
  double kg_pct() const;
  void add(const FrameError& o);
};
FrameError frame_error(uint32_t vertex_count, uint32_t target_count, const float* base,
                       const float* targets, const float* decoded_base,
                       const float* decoded_targets);

}  // namespace dmc
