#include "stream_writer.h"

#include "../common/format.h"
#include "../common/int_coder.h"
#include "../common/prediction.h"
#include "../common/residual_coder.h"
#include "../common/traversal.h"

namespace dmc {

namespace {

// Mirror of the decoder's FeatureDecoder: every call writes what the decoder
// will read at the same point of the same traversal. Coder is RangeEncoder,
// or BitCost to measure a plan without writing it.
template <typename Coder>
class FeatureEncoder {
 public:
  FeatureEncoder(const StreamPlan& p, Coder* flags, Coder* residuals)
      : N_(p.header.basis_size),
        s0_(p.header.strategy == kS0),
        C_(p.features),
        chosen_(p.chosen),
        flags_(flags),
        res_(residuals),
        seed_models_(N_),
        gate_models_(size_t(N_) * kResidualContexts),
        activity_(p.header.vertex_count, 0),
        offers_(p.header.vertex_count, 0),
        residual_(N_) {}

  void seed(uint32_t v, const uint32_t* known, int n) {
    const int32_t* rows[2] = {n > 0 ? row(known[0]) : nullptr, n > 1 ? row(known[1]) : nullptr};
    for (uint32_t j = 0; j < N_; ++j)
      encode_int(*res_, seed_models_[j], int32_t(row(v)[j] - seed_prediction(rows, n, j)));
    activity_[v] = 0;
  }

  bool flag(const Gate& g) {
    if (s0_) return true;
    int bit = chosen_[g.v4] == g.code;
    uint8_t& offers = offers_[g.v4];
    flags_->encode(flag_models_[offers < 2 ? offers : 2], bit);
    if (!bit && offers < 255) ++offers;
    return bit != 0;
  }

  void predict(const Gate& g) {
    const int32_t *a = row(g.v1), *b = row(g.v2), *c = row(g.v3), *d = row(g.v4);
    for (uint32_t j = 0; j < N_; ++j) residual_[j] = int32_t(d[j] - parallelogram(a, b, c, j));
    int bucket = tracker_.bucket(activity_[g.v1], activity_[g.v2], activity_[g.v3]);
    ResidualModels models{seed_models_.data(), gate_models_.data()};
    int32_t previous = 0;
    for (uint32_t j = 0; j < N_; ++j) {
      encode_int(*res_, gate_model(models, j, previous, bucket), residual_[j]);
      previous = residual_[j];
    }
    uint32_t act = activity_of(residual_.data(), N_);
    activity_[g.v4] = act;
    tracker_.add(act);
  }

  void isolated(uint32_t v, uint32_t previous) {
    if (previous == kNone) seed(v, nullptr, 0);
    else seed(v, &previous, 1);
  }

  bool failed() const { return false; }

 private:
  const int32_t* row(uint32_t v) const { return C_ + size_t(v) * N_; }

  uint32_t N_;
  bool s0_;
  const int32_t* C_;
  const uint32_t* chosen_;
  Coder* flags_;
  Coder* res_;
  std::vector<IntModel> seed_models_, gate_models_;
  std::vector<uint32_t> activity_;
  std::vector<uint8_t> offers_;
  std::vector<int32_t> residual_;
  BitModel flag_models_[3];
  ActivityTracker tracker_;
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
void walk_features(const StreamPlan& plan, Coder* flags, Coder* residuals) {
  const Adjacency& adj = *plan.adjacency;
  FeatureEncoder<Coder> fe(plan, flags, residuals);
  TraversalBuffers buffers(adj);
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
  h.predictor = kPredParallelogram;
  std::vector<uint8_t> flags, residuals;
  if (h.basis_size > 0) {
    RangeEncoder fenc(&flags), renc(&residuals);
    walk_features(plan, &fenc, &renc);
    if (h.strategy != kS0) fenc.finish();
    renc.finish();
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
