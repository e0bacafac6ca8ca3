#include "gate_select.h"

#include <deque>
#include <limits>
#include <queue>
#include <utility>

#include "../common/format.h"
#include "../common/traversal.h"

namespace dmc {

namespace {

struct Entry {
  float key;
  uint32_t code;
  bool operator>(const Entry& o) const { return key > o.key || (key == o.key && code > o.code); }
};

class Selector {
 public:
  Selector(const Adjacency& adj, const std::vector<float>& cost, uint8_t strategy)
      : adj_(adj), cost_(cost), strategy_(strategy) {
    const uint32_t V = adj.vertex_count;
    kmin_.assign(V, std::numeric_limits<float>::infinity());
    into_offset_.assign(V + 1, 0);
    for (uint32_t code = 0; code < cost.size(); ++code) {
      uint32_t far = far_slot(code);
      if (far == kNone) continue;
      uint32_t v4 = adj.opposite(far);
      kmin_[v4] = std::min(kmin_[v4], cost[code]);
      ++into_offset_[v4 + 1];
    }
    for (uint32_t v = 0; v < V; ++v) into_offset_[v + 1] += into_offset_[v];
    into_.resize(into_offset_[V]);
    std::vector<uint32_t> fill(into_offset_.begin(), into_offset_.end() - 1);
    for (uint32_t code = 0; code < cost.size(); ++code) {
      uint32_t far = far_slot(code);
      if (far != kNone) into_[fill[adj.opposite(far)]++] = code;
    }
  }

  std::vector<uint32_t> run() {
    const uint32_t V = adj_.vertex_count, M = adj_.triangle_count;
    chosen_.assign(V, kNone);
    known_.assign(V, 0);
    done_.assign(M, 0);
    for (uint32_t t = 0; t < M; ++t) {
      if (done_[t]) continue;
      for (int i = 0; i < 3; ++i) make_known(adj_.tris[3 * t + i]);
      expand(t);
      grow();
    }
    return chosen_;
  }

 private:
  uint32_t far_slot(uint32_t code) const { return adj_.neighbour(code >> 1, int(code & 1)); }

  float key(uint32_t code, uint32_t v4) const {
    float k = cost_[code];
    if (strategy_ == kS2) return k <= kmin_[v4] ? -1.0f : k;
    if (strategy_ == kS3) return k - kmin_[v4];
    return k;
  }

  void grow() {
    for (;;) {
      uint32_t code;
      if (!free_.empty()) {
        code = free_.front();
        free_.pop_front();
      } else if (!heap_.empty()) {
        code = heap_.top().code;
        heap_.pop();
      } else {
        return;
      }
      uint32_t far = far_slot(code);
      uint32_t t2 = far / 3;
      if (done_[t2]) continue;
      uint32_t v4 = adj_.opposite(far);
      if (!known_[v4]) {
        chosen_[v4] = code;
        make_known(v4);
      }
      expand(t2);
    }
  }

  void make_known(uint32_t v) {
    if (known_[v]) return;
    known_[v] = 1;
    for (uint32_t i = into_offset_[v]; i < into_offset_[v + 1]; ++i) {
      uint32_t code = into_[i];
      if (done_[(code >> 1) / 3] && !done_[far_slot(code) / 3]) free_.push_back(code);
    }
  }

  void expand(uint32_t t) {
    done_[t] = 1;
    for (uint32_t e = 0; e < 3; ++e)
      for (int dir = 0; dir < 2; ++dir) {
        uint32_t slot = 3 * t + e;
        uint32_t far = adj_.neighbour(slot, dir);
        if (far == kNone || done_[far / 3]) continue;
        uint32_t code = slot * 2 + uint32_t(dir);
        uint32_t v4 = adj_.opposite(far);
        if (known_[v4]) {
          free_.push_back(code);
        } else {
          heap_.push({key(code, v4), code});
        }
      }
  }

  const Adjacency& adj_;
  const std::vector<float>& cost_;
  uint8_t strategy_;
  std::vector<float> kmin_;
  std::vector<uint32_t> into_offset_, into_;
  std::vector<uint32_t> chosen_;
  std::vector<uint8_t> known_, done_;
  std::deque<uint32_t> free_;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> heap_;
};

}  // namespace

std::vector<uint32_t> select_gates(const Adjacency& adj, const std::vector<float>& cost,
                                   uint8_t strategy) {
  return Selector(adj, cost, strategy).run();
}

}  // namespace dmc
