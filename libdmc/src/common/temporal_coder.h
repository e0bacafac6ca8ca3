// Integer sequences over the T targets in three interleaved channels (x, y, z
// per target), as the average trajectory and each basis vector are laid out.
// Each channel is predicted from its own past (order 0: zero, 1: previous
// value, 2: linear extrapolation) because these signals are smooth in time.
#pragma once

#include <cstdint>

#include "format.h"
#include "int_coder.h"

namespace dmc {

constexpr int kTemporalContexts = 3;

struct TemporalModels {
  IntModel ctx[kTemporalContexts];
};

inline int64_t temporal_prediction(const int32_t* values, uint32_t index, int order) {
  // values is laid out [t * 3 + axis]; the channel's history is index - 3k.
  if (order == 0 || index < 3) return 0;
  int64_t prev = values[index - 3];
  if (order == 1 || index < 6) return prev;
  return 2 * prev - values[index - 6];
}

inline int temporal_context(int32_t previous_residual) {
  uint32_t a = previous_residual < 0 ? uint32_t(-int64_t(previous_residual))
                                     : uint32_t(previous_residual);
  return a == 0 ? 0 : (a <= 2 ? 1 : 2);
}

// Encodes count values (count a multiple of 3). Returns false if a residual
// is too large to code.
template <typename Coder>
inline bool encode_temporal(Coder& enc, TemporalModels& models, const int32_t* values,
                            uint32_t count, int order) {
  int32_t last[3] = {0, 0, 0};
  for (uint32_t i = 0; i < count; ++i) {
    int64_t r = int64_t(values[i]) - temporal_prediction(values, i, order);
    if (r > kMaxCodedMagnitude * 4 || r < -kMaxCodedMagnitude * 4) return false;
    encode_int(enc, models.ctx[temporal_context(last[i % 3])], int32_t(r));
    last[i % 3] = int32_t(r);
  }
  return true;
}

// Decodes count values into |values|. Returns false if a value leaves the
// allowed magnitude (a corrupt stream).
inline bool decode_temporal(RangeDecoder& dec, TemporalModels& models, int32_t* values,
                            uint32_t count, int order) {
  int32_t last[3] = {0, 0, 0};
  for (uint32_t i = 0; i < count; ++i) {
    int32_t r = decode_int(dec, models.ctx[temporal_context(last[i % 3])]);
    int64_t v = temporal_prediction(values, i, order) + r;
    if (v > kMaxCodedMagnitude || v < -kMaxCodedMagnitude) return false;
    values[i] = int32_t(v);
    last[i % 3] = r;
  }
  return true;
}

}  // namespace dmc
