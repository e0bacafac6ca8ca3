// Triangle adjacency across edges, built the same way by encoder and decoder.
//
// Degenerate triangles (a repeated index) are dropped. Every remaining
// triangle t has three edge slots s = 3t + e, e = 0: (t0,t1), 1: (t1,t2),
// 2: (t2,t0). Slots are sorted by (min vertex, max vertex, slot); slots with
// the same edge form a run in ascending triangle order, and a slot's
// neighbours across its edge are the slots just before and after it in that
// run. For a manifold edge that is the one other triangle; an edge shared by
// m > 2 triangles becomes a chain, which keeps the gate count linear.
#pragma once

#include <cstddef>
#include <cstdint>

#include "arena.h"

namespace dmc {

struct Adjacency {
  uint32_t vertex_count = 0;
  uint32_t triangle_count = 0;  // after dropping degenerate ones
  const uint32_t* tris = nullptr;    // 3 * triangle_count
  const uint64_t* sorted = nullptr;  // (max vertex << 32) | slot, by edge
  const uint32_t* pos = nullptr;     // slot -> index into sorted

  uint32_t slot_min(uint32_t slot) const {
    uint32_t a = edge_a(slot), b = edge_b(slot);
    return a < b ? a : b;
  }
  uint32_t edge_a(uint32_t slot) const { return tris[slot]; }
  uint32_t edge_b(uint32_t slot) const {
    uint32_t e = slot % 3;
    return tris[slot - e + (e == 2 ? 0 : e + 1)];
  }
  uint32_t opposite(uint32_t slot) const {
    uint32_t e = slot % 3;
    return tris[slot - e + (e == 0 ? 2 : e - 1)];
  }
  // The neighbour slot across |slot|'s edge in direction |dir| (0: before,
  // 1: after in the run), or UINT32_MAX.
  uint32_t neighbour(uint32_t slot, int dir) const {
    uint64_t p = pos[slot];
    uint64_t total = uint64_t(triangle_count) * 3;
    if (dir == 0 ? p == 0 : p + 1 >= total) return UINT32_MAX;
    uint64_t q = dir == 0 ? p - 1 : p + 1;
    uint32_t other = uint32_t(sorted[q]);
    if ((sorted[q] >> 32) != (sorted[p] >> 32) || slot_min(other) != slot_min(slot))
      return UINT32_MAX;
    return other;
  }
  // The vertex of triangle |t| that is not on edge (a, b).
  uint32_t apex(uint32_t t, uint32_t a, uint32_t b) const {
    const uint32_t* v = tris + 3 * size_t(t);
    if (v[0] != a && v[0] != b) return v[0];
    if (v[1] != a && v[1] != b) return v[1];
    return v[2];
  }
};

struct AdjacencyStorage {
  uint32_t* tris;
  uint64_t* sorted;
  uint32_t* pos;
  uint32_t* offsets;  // vertex_count + 1
};

// Reserves storage for up to |max_triangles| triangles over |vertex_count|
// vertices. In sizing mode the pointers are null.
AdjacencyStorage reserve_adjacency(Arena& arena, uint32_t vertex_count, uint32_t max_triangles);

// Fills |adj| from a triangle list. Returns false if an index is out of range.
bool build_adjacency(const uint32_t* indices, size_t triangle_count, uint32_t vertex_count,
                     const AdjacencyStorage& storage, Adjacency* adj);

}  // namespace dmc
