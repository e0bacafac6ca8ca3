// The encoder's working state for one primitive and the steps every
// configuration (N, k) shares: set-up, quantisation steps, basis coding,
// feature fitting and gate choice. Rate control and tools build on these.
#pragma once

#include <cstdint>
#include <vector>

#include "../common/mesh_adjacency.h"
#include "../common/stream_header.h"
#include "basis_coder.h"
#include "dmc/dmc_encode.h"
#include "pca.h"
#include "stream_writer.h"

namespace dmc {

struct Problem {
  uint32_t V = 0, T = 0;
  // T x V x 3, original frames minus the decoded base (or the targets as
  // given, with keep_displacements), in float: half the
  // memory of the largest array, and its rounding (2^-24 of a displacement)
  // is far below any quantisation step. The exact error is measured
  // against the source frames.
  std::vector<float> disp;
  const float* src_base = nullptr;     // V x 3, the input's base
  const float* src_targets = nullptr;  // T x V x 3, the input's targets
  const float* src_dbase = nullptr;    // V x 3, the base as loaders decode it
  std::vector<float> base;   // V x 3, positions the decoder is given for prediction
  // The base's squared error: in frame 0 alone, and what it leaves in all
  // frames together (frame 0's, or every frame's with keep_displacements).
  double frame0_err_sq = 0, base_err_sq = 0, base_max_err = 0;
  double denom_sq = 0;       // ||B - B~||^2 over all F frames
  double mean_edge = 0;      // E(l)
  const std::vector<uint32_t>* indices = nullptr;
  uint32_t hash = 0;
  std::vector<uint32_t> tris, pos, offsets;
  std::vector<uint64_t> sorted;
  Adjacency adj;
  int threads = 1;
};

Status validate(const MorphPrimitive& p);
void set_up(const MorphPrimitive& p, int threads, Problem* pr);

// Q for a header k in 1/256 bit units.
double q_of(const Problem& pr, int q8);

struct Steps {
  double average;
  std::vector<double> basis;
};

// Equal rate-distortion slopes: a basis value's error is weighted by its
// component's energy lambda_j, an average value's by V, a feature's by 1, so
// steps of Q / sqrt(weight) balance them (scaled by basis_precision).
Steps steps_for(const Problem& pr, const Pca& pca, uint32_t n, double q, double precision);

StreamHeader header_for(const Problem& pr, uint32_t n, int q8, const EncodeOptions& o);

// Gate choice for S1..S3 (empty for S0).
std::vector<uint32_t> choose_gates(const Problem& pr, const std::vector<int32_t>& feats, uint32_t n,
                                   const EncodeOptions& o);

// Everything one (N, k) needs to be written.
struct Configuration {
  StreamHeader header;
  const Adjacency* adjacency = nullptr;
  CodedBasis basis;
  std::vector<int32_t> features;
  std::vector<uint32_t> chosen;
  std::vector<double> real, gram;  // for rate-distortion optimised quantisation
  double lambda = 0;
  const float* base = nullptr;
  StreamPlan plan() const;
};

// With |coef| (V x ncoef exact-PCA coefficients) the features are those
// rounded, for fast estimates; without, they are fitted to the decoded basis.
Configuration configure(const Problem& pr, const Pca& pca, uint32_t n, int q8, const EncodeOptions& o,
                        const std::vector<double>* coef, uint32_t ncoef);

}  // namespace dmc
