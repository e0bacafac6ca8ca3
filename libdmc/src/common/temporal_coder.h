// Integer sequences over the T targets in three interleaved channels (x, y, z
// per target), as the average trajectory and each basis vector are laid out.
// Each channel is predicted from its own past (order 0: zero, 1: previous
// value, 2: linear extrapolation) because these signals are smooth in time.
// One adaptive context serves a whole section (all basis vectors in turn):
// its models are indexed by an expected magnitude built from the channel's
// last residual, the previous residual of the sequence and a running mean.
#pragma once

#include <cstdint>

#include "format.h"
#include "int_coder.h"
#include "token_coder.h"

namespace dmc {

struct TemporalModels {
  IntModel bucket[kMagnitudeBuckets];
  uint32_t mean = 16;
};

inline int64_t temporal_prediction(const int32_t* values, uint32_t index, int order) {
  // values is laid out [t * 3 + axis]; the channel's history is index - 3k.
  if (order == 0 || index < 3) return 0;
  int64_t prev = values[index - 3];
  if (order == 1 || index < 6) return prev;
  return 2 * prev - values[index - 6];
}

// Bitstream 2.x: the same contexts over rANS tokens.
struct TemporalModels2 {
  SymbolModel bucket[kMagnitudeBuckets];
  BitModel sign[kMagnitudeBuckets];
  uint32_t mean = 16;
  TemporalModels2() {
    for (int b = 0; b < kMagnitudeBuckets; ++b) bucket[b] = SymbolModel(bucket_centre(b));
  }
};

struct TemporalState {
  int32_t last[3] = {0, 0, 0};
  int32_t previous = 0;
  template <typename Models>
  int context(const Models& m, uint32_t i) const {
    uint64_t e = (uint64_t(m.mean) + 32 * uint64_t(magnitude(last[i % 3])) +
                  16 * uint64_t(magnitude(previous))) / 4;
    return magnitude_bucket(e);
  }
  template <typename Models>
  void update(Models& m, uint32_t i, int32_t r) {
    m.mean = update_mean(m.mean, r);
    last[i % 3] = r;
    previous = r;
  }
};

// Encodes count values (count a multiple of 3). Returns false if a residual
// is too large to code.
template <typename Coder>
inline bool encode_temporal(Coder& enc, TemporalModels& models, const int32_t* values,
                            uint32_t count, int order) {
  TemporalState st;
  for (uint32_t i = 0; i < count; ++i) {
    int64_t r = int64_t(values[i]) - temporal_prediction(values, i, order);
    if (r > kMaxCodedMagnitude * 4 || r < -kMaxCodedMagnitude * 4) return false;
    encode_int(enc, models.bucket[st.context(models, i)], int32_t(r));
    st.update(models, i, int32_t(r));
  }
  return true;
}

// Decodes count values into |values|. Returns false if a value leaves the
// allowed magnitude (a corrupt stream).
inline bool decode_temporal(RangeDecoder& dec, TemporalModels& models, int32_t* values,
                            uint32_t count, int order) {
  TemporalState st;
  for (uint32_t i = 0; i < count; ++i) {
    int32_t r = decode_int(dec, models.bucket[st.context(models, i)]);
    int64_t v = temporal_prediction(values, i, order) + r;
    if (v > kMaxCodedMagnitude || v < -kMaxCodedMagnitude) return false;
    values[i] = int32_t(v);
    st.update(models, i, r);
  }
  return true;
}

inline bool encode_temporal2(RansEncoder& enc, TemporalModels2& models, const int32_t* values, uint32_t count,
                             int order) {
  TemporalState st;
  for (uint32_t i = 0; i < count; ++i) {
    int64_t r = int64_t(values[i]) - temporal_prediction(values, i, order);
    if (r > kMaxCodedMagnitude * 4 || r < -kMaxCodedMagnitude * 4) return false;
    const int c = st.context(models, i);
    put_token_int(enc, models.bucket[c], models.sign[c], int32_t(r));
    st.update(models, i, int32_t(r));
  }
  return true;
}

inline bool decode_temporal2(RansDecoder& dec, TemporalModels2& models, int32_t* values, uint32_t count, int order) {
  TemporalState st;
  bool bad = false;
  for (uint32_t i = 0; i < count; ++i) {
    const int c = st.context(models, i);
    int32_t r = get_token_int(dec, models.bucket[c], models.sign[c], bad);
    int64_t v = temporal_prediction(values, i, order) + r;
    if (v > kMaxCodedMagnitude || v < -kMaxCodedMagnitude) return false;
    values[i] = int32_t(v);
    st.update(models, i, r);
  }
  return !bad;
}

}  // namespace dmc
