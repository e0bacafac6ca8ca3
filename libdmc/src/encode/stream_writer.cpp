#include "stream_writer.h"

#include "../common/format.h"
#include "../common/int_coder.h"
#include "../common/prediction.h"
#include "../common/range_coder.h"
#include "../common/rans_coder.h"
#include "../common/residual_coder.h"
#include "../common/traversal.h"

namespace dmc {

namespace {

// The 2.x flag and residual sections, written as the walk below decides
// each vertex (its 1.0 models still price the rate-distortion choices).
class Writer2 {
 public:
  Writer2(uint32_t V, uint32_t N)
      : N_(N), ref_bits_(reference_bits(V)), seed_tokens_(N), seed_signs_(N), mean_(N, 16), counts_(V, 0) {}

  void flag(int context, int bit) { flags_.put_bit(flag_models_[context], bit); }

  // |may_refer|: the vertex had no known neighbour, so a reference flag is coded.
  void seed(uint32_t v, bool may_refer, uint32_t ref, const int32_t* values) {
    if (may_refer) {
      res_.put_bit(models_.reference, ref != kNone);
      if (ref != kNone) {
        if (ref_bits_ > 16) res_.put_raw(ref >> 16, ref_bits_ - 16);
        res_.put_raw(ref & 0xFFFF, ref_bits_ > 16 ? 16 : ref_bits_);
      }
    }
    for (uint32_t j = 0; j < N_; ++j) put_token_int(res_, seed_tokens_[j], seed_signs_[j], values[j]);
    counts_[v] = 0;
  }

  void gate(uint32_t v, uint32_t v1, uint32_t v2, uint32_t v3, const int32_t* stored) {
    const int32_t *r1 = stored + size_t(v1) * N_, *r2 = stored + size_t(v2) * N_, *r3 = stored + size_t(v3) * N_;
    const int32_t* r = stored + size_t(v) * N_;
    uint32_t count = N_;
    while (count > 0 && r[count - 1] == 0) --count;
    const uint32_t groups = (count + kCountGroup - 1) / kCountGroup;
    count = coded_components(groups, N_);
    const uint32_t predicted = count_prediction(counts_[v1], counts_[v2], counts_[v3]);
    const int c = count_class(predicted);
    put_token_int(res_, models_.count[c], models_.count_sign[c], int32_t(groups) - int32_t(predicted));
    counts_[v] = groups;
    uint64_t scaled = 0;
    for (uint32_t j = 0; j < count; ++j) {
      const int g = component_group(j);
      const uint64_t x = expected_magnitude(mean_[j], r1[j], r2[j], r3[j], scaled);
      put_token_int(res_, models_.magnitude[g][magnitude_bucket(x)], models_.sign[g][sign_context(r1[j], r2[j], r3[j])],
                    r[j]);
      scaled = r[j] == 0 ? 0 : rescaled(magnitude(r[j]), mean_[j + 1 < count ? j + 1 : j], mean_[j]);
      mean_[j] = update_mean(mean_[j], r[j]);
    }
  }

  void finish(std::vector<uint8_t>* flags, std::vector<uint8_t>* residuals, bool with_flags) const {
    if (with_flags) flags_.finish(flags);
    res_.finish(residuals);
  }

  static constexpr uint32_t kNone = UINT32_MAX;

 private:
  uint32_t N_;
  int ref_bits_;
  RansEncoder flags_, res_;
  ResidualModels2 models_;
  BitModel flag_models_[3];
  std::vector<SymbolModel> seed_tokens_;
  std::vector<BitModel> seed_signs_;
  std::vector<uint32_t> mean_, counts_;
};

// Mirror of the decoder's FeatureDecoder: every call writes what the decoder
// will read at the same point of the same traversal. Coder is RangeEncoder,
// or BitCost to measure a plan without writing it.
template <typename Coder>
class FeatureEncoder {
 public:
  FeatureEncoder(const StreamPlan& p, const uint8_t* known, Coder* flags, Coder* residuals, Writer2* out2)
      : out2_(out2),
        N_(p.header.basis_size),
        V_(p.header.vertex_count),
        s0_(p.header.strategy == kS0),
        geometric_(p.header.predictor == kPredGeometric),
        ref_bits_(reference_bits(p.header.vertex_count)),
        C_(p.features, p.features + size_t(p.header.vertex_count) * p.header.basis_size),
        chosen_(p.chosen),
        real_(p.real),
        gram_(p.gram),
        lambda_(p.real && p.gram ? p.lambda : 0),
        base_(p.base),
        known_(known),
        flags_(flags),
        res_(residuals),
        seed_models_(N_),
        means_(N_, 16),
        stored_(size_t(V_) * N_, 0),
        contexts_(models_, means_.data(), N_),
        offers_(p.header.vertex_count, 0) {
    known_list_.reserve(V_);
  }

  void seed(uint32_t v, const uint32_t* known, int n) {
    const int32_t* rows[2] = {n > 0 ? row(known[0]) : nullptr, n > 1 ? row(known[1]) : nullptr};
    const bool may_refer = n == 0;
    uint32_t ref = kNone;
    if (n == 0) {
      ref = best_reference(v);
      res_->encode(models_.reference, ref != kNone);
      if (ref != kNone) {
        res_->encode_direct(ref, ref_bits_);
        rows[0] = row(ref);
        n = 1;
      }
    }
    seed_values_.resize(N_);
    for (uint32_t j = 0; j < N_; ++j) {
      seed_values_[j] = int32_t(row(v)[j] - seed_prediction(rows, n, j));
      encode_int(*res_, seed_models_[j], seed_values_[j]);
    }
    if (out2_) out2_->seed(v, may_refer, ref, seed_values_.data());
    known_list_.push_back(v);
  }

  bool flag(const Gate& g) {
    if (s0_) return true;
    int bit = chosen_[g.v4] == g.code;
    uint8_t& offers = offers_[g.v4];
    flags_->encode(flag_models_[offers < 2 ? offers : 2], bit);
    if (out2_) out2_->flag(offers < 2 ? offers : 2, bit);
    if (!bit && offers < 255) ++offers;
    return bit != 0;
  }

  void predict(const Gate& g) {
    const int32_t *a = row(g.v1), *b = row(g.v2), *c = row(g.v3);
    int32_t* d = &C_[size_t(g.v4) * N_];
    GateWeights w;
    if (geometric_)
      w = geometric_weights(base_ + 3 * size_t(g.v1), base_ + 3 * size_t(g.v2), base_ + 3 * size_t(g.v3),
                            base_ + 3 * size_t(g.v4));
    const int32_t *r1 = stored(g.v1), *r2 = stored(g.v2), *r3 = stored(g.v3);
    int32_t* res = &stored_[size_t(g.v4) * N_];
    contexts_.begin();
    if (lambda_ > 0) start_rdo(g.v4, d);
    for (uint32_t j = 0; j < N_; ++j) {
      int32_t r = int32_t(d[j] - gate_prediction(a, b, c, j, w));
      IntModel& m = contexts_.model(j, r1[j], r2[j], r3[j]);
      BitModel& s = contexts_.sign(j, r1[j], r2[j], r3[j]);
      if (lambda_ > 0 && r != 0) r = rdo_step(d, j, r, m, s);
      encode_signed(*res_, m, s, r);
      res[j] = r;
      contexts_.absorb(j, r);
    }
    if (out2_) out2_->gate(g.v4, g.v1, g.v2, g.v3, stored_.data());
    known_list_.push_back(g.v4);
  }

  bool failed() const { return false; }

 private:
  const int32_t* row(uint32_t v) const { return &C_[size_t(v) * N_]; }

  // g = G (c - c*): the gradient of this vertex's squared error in the
  // feature coordinates, kept current as components change.
  void start_rdo(uint32_t v, const int32_t* c) {
    grad_.assign(N_, 0.0);
    const double* x = real_ + size_t(v) * N_;
    for (uint32_t i = 0; i < N_; ++i) {
      double s = 0;
      for (uint32_t k = 0; k < N_; ++k) s += gram_[size_t(i) * N_ + k] * (double(c[k]) - x[k]);
      grad_[i] = s;
    }
  }

  int32_t rdo_step(int32_t* c, uint32_t j, int32_t r, const IntModel& m, const BitModel& s) {
    const int32_t delta = r > 0 ? -1 : 1;
    if (int64_t(c[j]) + delta > kMaxCodedMagnitude || int64_t(c[j]) + delta < -kMaxCodedMagnitude) return r;
    double added = gram_[size_t(j) * N_ + j] + 2 * delta * grad_[j];  // error of c_j + delta
    double saved = signed_cost(m, s, r, BitCost::cost_of) - signed_cost(m, s, r + delta, BitCost::cost_of);
    if (added >= lambda_ * gram_[size_t(j) * N_ + j] * saved) return r;
    c[j] += delta;
    for (uint32_t i = 0; i < N_; ++i) grad_[i] += gram_[size_t(i) * N_ + j] * delta;
    return r + delta;
  }
  const int32_t* stored(uint32_t v) const { return &stored_[size_t(v) * N_]; }

  // The decoded vertex whose features are closest (L1) to v's, if it beats
  // predicting from zero; a bounded, evenly spread sample of candidates.
  uint32_t best_reference(uint32_t v) const {
    const int32_t* x = row(v);
    uint64_t best = 0;
    for (uint32_t j = 0; j < N_; ++j) best += magnitude(x[j]);
    uint32_t best_ref = kNone;
    const size_t n = known_list_.size(), cap = 8192;
    const size_t step = n > cap ? n / cap : 1;
    for (size_t i = 0; i < n; i += step) {
      uint32_t r = known_list_[i];
      const int32_t* y = row(r);
      uint64_t d = 0;
      for (uint32_t j = 0; j < N_ && d < best; ++j) d += magnitude(int32_t(int64_t(x[j]) - y[j]));
      if (d < best) {
        best = d;
        best_ref = r;
      }
    }
    return best_ref;
  }

  static constexpr uint32_t kNone = Writer2::kNone;
  Writer2* out2_;
  std::vector<int32_t> seed_values_;
  uint32_t N_, V_;
  bool s0_, geometric_;
  int ref_bits_;
  std::vector<int32_t> C_;  // features, adjusted by the rate-distortion choices
  const uint32_t* chosen_;
  const double* real_;
  const double* gram_;
  double lambda_;
  std::vector<double> grad_;
  const float* base_;
  const uint8_t* known_;
  Coder* flags_;
  Coder* res_;
  std::vector<IntModel> seed_models_;
  ResidualModels models_;
  std::vector<uint32_t> means_;
  std::vector<int32_t> stored_;  // gate residuals, as the decoder keeps them
  ResidualContexts contexts_;
  std::vector<uint8_t> offers_;
  std::vector<uint32_t> known_list_;
  BitModel flag_models_[3];
};

struct TraversalBuffers {
  std::vector<uint8_t> tri_done, known;
  std::vector<uint32_t> queue, wait_head, wait_gate, wait_next;

  explicit TraversalBuffers(const Adjacency& adj) {
    uint64_t gates = 6 * uint64_t(adj.triangle_count);
    tri_done.resize(adj.triangle_count);
    known.resize(adj.vertex_count);
    queue.resize(gates + 1);
    wait_head.resize(adj.vertex_count);
    wait_gate.resize(gates);
    wait_next.resize(gates);
  }
  TraversalStorage storage() {
    return {tri_done.data(), known.data(), queue.data(),
            wait_head.data(), wait_gate.data(), wait_next.data()};
  }
};

template <typename Coder>
void walk_features(const StreamPlan& plan, Coder* flags, Coder* residuals, Writer2* out2 = nullptr) {
  const Adjacency& adj = *plan.adjacency;
  TraversalBuffers buffers(adj);
  FeatureEncoder<Coder> fe(plan, buffers.known.data(), flags, residuals, out2);
  Traversal<FeatureEncoder<Coder>> walk(adj, buffers.storage());
  walk.run(fe);
}

}  // namespace

double estimate_feature_bits(const StreamPlan& plan, double* flag_bits) {
  BitCost flags, residuals;
  if (plan.header.basis_size > 0) walk_features(plan, &flags, &residuals);
  if (flag_bits) *flag_bits = flags.bits();
  return flags.bits() + residuals.bits();
}

std::vector<uint8_t> write_stream(StreamPlan plan) {
  StreamHeader& h = plan.header;
  h.major = kMajor;
  h.minor = kMinor;
  h.flags = 0;
  std::vector<uint8_t> flags, residuals;
  if (h.basis_size > 0) {
    BitCost fcost, rcost;
    Writer2 out2(h.vertex_count, h.basis_size);
    walk_features(plan, &fcost, &rcost, &out2);
    out2.finish(&flags, &residuals, h.strategy != kS0);
  }
  const CodedBasis& b = *plan.basis;
  h.section_size[kAverage] = uint32_t(b.average_section.size());
  h.section_size[kBasis] = h.basis_size ? uint32_t(b.basis_section.size()) : 0;
  h.section_size[kFlags] = uint32_t(flags.size());
  h.section_size[kResiduals] = uint32_t(residuals.size());
  std::vector<uint8_t> out;
  write_header(h, out);
  out.insert(out.end(), b.average_section.begin(), b.average_section.end());
  if (h.basis_size) out.insert(out.end(), b.basis_section.begin(), b.basis_section.end());
  out.insert(out.end(), flags.begin(), flags.end());
  out.insert(out.end(), residuals.begin(), residuals.end());
  seal_stream(out);
  return out;
}

}  // namespace dmc
