#include "basis_coder.h"

#include <algorithm>
#include <cmath>

#include "../common/byte_io.h"
#include "../common/format.h"
#include "../common/temporal_coder.h"

namespace dmc {

namespace {

int32_t quantise(double value, double step) {
  double q = std::nearbyint(value / step);
  double cap = double(kMaxCodedMagnitude);
  return int32_t(std::max(-cap, std::min(cap, q)));
}

// The cheapest temporal predictor order for one sequence, given the models'
// state before it; |models| is advanced as that order leaves them.
int best_order(const std::vector<int32_t>& values, TemporalModels* models) {
  int best = 0;
  double best_bits = 0;
  TemporalModels best_state;
  for (int order = 0; order <= kMaxTemporalOrder; ++order) {
    BitCost cost;
    TemporalModels trial = *models;
    encode_temporal(cost, trial, values.data(), uint32_t(values.size()), order);
    if (order == 0 || cost.bits() < best_bits) {
      best = order;
      best_bits = cost.bits();
      best_state = trial;
    }
  }
  *models = best_state;
  return best;
}

}  // namespace

CodedBasis code_basis(const Pca& pca, uint32_t n, double q, double average_step,
                      const std::vector<double>& basis_steps) {
  const uint32_t D = pca.dim;
  CodedBasis out;
  out.basis_size = n;

  std::vector<int32_t> ints(D);
  float avg_step = float(average_step);
  for (uint32_t r = 0; r < D; ++r) ints[r] = quantise(pca.mean[r], double(avg_step));
  TemporalModels fresh;
  int order = best_order(ints, &fresh);
  put_f32(out.average_section, avg_step);
  put_u8(out.average_section, uint8_t(order));
  {
    RansEncoder enc;
    TemporalModels2 models;
    encode_temporal2(enc, models, ints.data(), D, order);
    enc.finish(&out.average_section);
  }
  out.average.resize(D);
  for (uint32_t r = 0; r < D; ++r) out.average[r] = float(ints[r]) * avg_step;

  if (n == 0) return out;
  std::vector<std::vector<int32_t>> comp(n, std::vector<int32_t>(D));
  out.basis.resize(size_t(D) * n);
  TemporalModels shared;
  for (uint32_t j = 0; j < n; ++j) {
    float step = float(basis_steps[j] * q);
    for (uint32_t r = 0; r < D; ++r) comp[j][r] = quantise(pca.vectors(r, j) * q, double(step));
    put_f32(out.basis_section, step);
    put_u8(out.basis_section, uint8_t(best_order(comp[j], &shared)));
    for (uint32_t r = 0; r < D; ++r) out.basis[size_t(r) * n + j] = float(comp[j][r]) * step;
  }
  RansEncoder enc;
  TemporalModels2 models;  // one adaptive context for the whole section
  for (uint32_t j = 0; j < n; ++j) encode_temporal2(enc, models, comp[j].data(), D, out.basis_section[5 * j + 4]);
  enc.finish(&out.basis_section);
  return out;
}

}  // namespace dmc
