#include "mesh_adjacency.h"

#include <algorithm>

namespace dmc {

AdjacencyStorage reserve_adjacency(Arena& arena, uint32_t vertex_count, uint32_t max_triangles) {
  AdjacencyStorage s;
  s.tris = arena.alloc<uint32_t>(uint64_t(max_triangles) * 3);
  s.sorted = arena.alloc<uint64_t>(uint64_t(max_triangles) * 3);
  s.pos = arena.alloc<uint32_t>(uint64_t(max_triangles) * 3);
  s.offsets = arena.alloc<uint32_t>(uint64_t(vertex_count) + 1);
  return s;
}

bool build_adjacency(const uint32_t* indices, size_t triangle_count, uint32_t vertex_count,
                     const AdjacencyStorage& st, Adjacency* adj) {
  uint32_t m = 0;
  for (size_t t = 0; t < triangle_count; ++t) {
    uint32_t a = indices[3 * t], b = indices[3 * t + 1], c = indices[3 * t + 2];
    if (a >= vertex_count || b >= vertex_count || c >= vertex_count) return false;
    if (a == b || b == c || a == c) continue;
    st.tris[3 * m] = a;
    st.tris[3 * m + 1] = b;
    st.tris[3 * m + 2] = c;
    ++m;
  }
  adj->vertex_count = vertex_count;
  adj->triangle_count = m;
  adj->tris = st.tris;
  adj->sorted = st.sorted;
  adj->pos = st.pos;

  // Counting sort of slots by their smaller vertex; slots enter each bucket in
  // ascending order, and a sort by (max vertex, slot) finishes each bucket.
  uint32_t* off = st.offsets;
  std::fill(off, off + vertex_count + 1, 0u);
  uint32_t slots = 3 * m;
  for (uint32_t s = 0; s < slots; ++s) ++off[adj->slot_min(s) + 1];
  for (uint32_t v = 0; v < vertex_count; ++v) off[v + 1] += off[v];
  // pos doubles as the fill cursor per bucket until the final pass.
  for (uint32_t s = 0; s < slots; ++s) {
    uint32_t a = adj->edge_a(s), b = adj->edge_b(s);
    uint32_t lo = a < b ? a : b, hi = a < b ? b : a;
    st.sorted[off[lo]++] = (uint64_t(hi) << 32) | s;
  }
  // off[v] now holds the end of bucket v; bucket v starts at off[v - 1].
  uint32_t begin = 0;
  for (uint32_t v = 0; v < vertex_count; ++v) {
    uint32_t end = off[v];
    if (end - begin > 1) std::sort(st.sorted + begin, st.sorted + end);
    begin = end;
  }
  for (uint32_t i = 0; i < slots; ++i) st.pos[uint32_t(st.sorted[i])] = i;
  return true;
}

}  // namespace dmc
