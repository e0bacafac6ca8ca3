// The decoder-order traversal (spec/bitstream.md, "Traversal"). Encoder and
// decoder run this same code, so both meet the same gates in the same order;
// they differ only in the Visitor that answers the gate flags and handles
// each newly reached vertex.
//
// A gate is an edge slot of a processed triangle plus a direction to the
// neighbouring triangle across that edge. Gates wait in a FIFO queue. A gate
// whose far triangle is processed is dropped; one whose apex vertex is known
// expands silently; otherwise the visitor gives its 'used' flag: a used gate
// predicts the apex by the parallelogram rule and expands, an unused one waits
// on its apex and re-enters the queue when that vertex becomes known.
#pragma once

#include <cstdint>
#ifdef DMC_FUZZING_CHECKS
#include <cstdlib>
#endif

#include "arena.h"
#include "mesh_adjacency.h"

// Invariants the fuzz build checks (the storage bounds of the spec, section 8).
#ifdef DMC_FUZZING_CHECKS
#define DMC_TRAVERSAL_INVARIANT(c) \
  do {                             \
    if (!(c)) std::abort();        \
  } while (0)
#else
#define DMC_TRAVERSAL_INVARIANT(c) \
  do {                             \
  } while (0)
#endif

namespace dmc {

constexpr uint32_t kNone = UINT32_MAX;

struct Gate {
  uint32_t code;  // slot * 2 + direction
  uint32_t slot;  // edge slot of the processed triangle t1
  uint32_t far;   // edge slot of the neighbouring triangle t2
  uint32_t v1, v2, v3, v4;
};

struct TraversalStorage {
  uint8_t* tri_done;     // triangle_count
  uint8_t* known;        // vertex_count
  uint32_t* queue;       // ring of gate codes, 6 * triangles + 1
  uint32_t* wait_head;   // vertex_count
  uint32_t* wait_gate;   // 6 * triangles
  uint32_t* wait_next;   // 6 * triangles
};

TraversalStorage reserve_traversal(Arena& arena, uint32_t vertex_count, uint32_t max_triangles);

// Visitor concept:
//   void seed(uint32_t v, const uint32_t* known, int known_count);
//       v reached without a gate: the first vertices of a component (with
//       the vertices of its seed triangle known so far), or an isolated one
//       (none known)
//   bool flag(const Gate& g);               // only for gates with unknown v4
//   void predict(const Gate& g);            // v4 from v1, v2, v3
//   bool failed() const;                    // stops the walk early
// TraversalStorage::known tells the visitor which vertices are decoded.
template <typename Visitor>
class Traversal {
 public:
  Traversal(const Adjacency& adj, const TraversalStorage& st)
      : adj_(adj), st_(st), capacity_(6 * uint64_t(adj.triangle_count) + 1) {}

  void run(Visitor& vis) {
    const uint32_t V = adj_.vertex_count, M = adj_.triangle_count;
    for (uint32_t v = 0; v < V; ++v) {
      st_.known[v] = 0;
      st_.wait_head[v] = kNone;
    }
    for (uint32_t t = 0; t < M; ++t) st_.tri_done[t] = 0;
    pool_used_ = 0;
    for (uint32_t t = 0; t < M && !vis.failed(); ++t) {
      if (st_.tri_done[t]) continue;
      seed(vis, t);
      expand(t);
      drain(vis);
    }
    for (uint32_t v = 0; v < V && !vis.failed(); ++v) {
      if (st_.known[v]) continue;
      vis.seed(v, nullptr, 0);
      st_.known[v] = 1;
    }
  }

 private:
  void seed(Visitor& vis, uint32_t t) {
    uint32_t known[3];
    int n = 0;
    for (int i = 0; i < 3; ++i) {
      uint32_t v = adj_.tris[3 * t + i];
      if (!st_.known[v]) {
        vis.seed(v, known, n);
        mark_known(v);
      }
      known[n++] = v;
    }
  }

  void expand(uint32_t t) {
    st_.tri_done[t] = 1;
    for (uint32_t e = 0; e < 3; ++e) {
      uint32_t slot = 3 * t + e;
      for (int dir = 0; dir < 2; ++dir) {
        uint32_t far = adj_.neighbour(slot, dir);
        if (far != kNone && !st_.tri_done[far / 3]) push(slot * 2 + uint32_t(dir));
      }
    }
  }

  void drain(Visitor& vis) {
    while (head_ != tail_ && !vis.failed()) {
      uint32_t code = st_.queue[head_];
      head_ = head_ + 1 == capacity_ ? 0 : head_ + 1;
#ifdef DMC_FUZZING_CHECKS
      --queued_;
#endif
      Gate g = make_gate(code);
      uint32_t t2 = g.far / 3;
      if (st_.tri_done[t2]) continue;
      if (st_.known[g.v4]) {
        expand(t2);
      } else if (vis.flag(g)) {
        vis.predict(g);
        mark_known(g.v4);
        expand(t2);
      } else {
        wait(g.v4, code);
      }
    }
  }

  Gate make_gate(uint32_t code) const {
    Gate g;
    g.code = code;
    g.slot = code >> 1;
    g.far = adj_.neighbour(g.slot, int(code & 1));
    g.v1 = adj_.edge_a(g.slot);
    g.v2 = adj_.edge_b(g.slot);
    g.v3 = adj_.opposite(g.slot);
    g.v4 = adj_.opposite(g.far);
    return g;
  }

  void push(uint32_t code) {
#ifdef DMC_FUZZING_CHECKS
    DMC_TRAVERSAL_INVARIANT(queued_ + 1 < capacity_);  // the ring never overwrites
    ++queued_;
#endif
    st_.queue[tail_] = code;
    tail_ = tail_ + 1 == capacity_ ? 0 : tail_ + 1;
  }

  void wait(uint32_t v, uint32_t code) {
    DMC_TRAVERSAL_INVARIANT(uint64_t(pool_used_) < capacity_ - 1);  // a gate waits once
    uint32_t node = pool_used_++;
    st_.wait_gate[node] = code;
    st_.wait_next[node] = st_.wait_head[v];
    st_.wait_head[v] = node;
  }

  void mark_known(uint32_t v) {
    st_.known[v] = 1;
    for (uint32_t n = st_.wait_head[v]; n != kNone; n = st_.wait_next[n]) push(st_.wait_gate[n]);
    st_.wait_head[v] = kNone;
  }

  const Adjacency& adj_;
  TraversalStorage st_;
  uint64_t capacity_;
  uint64_t head_ = 0, tail_ = 0;
  uint32_t pool_used_ = 0;
#ifdef DMC_FUZZING_CHECKS
  uint64_t queued_ = 0;
#endif
};

}  // namespace dmc
