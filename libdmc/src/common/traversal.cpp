#include "traversal.h"

namespace dmc {

TraversalStorage reserve_traversal(Arena& arena, uint32_t vertex_count, uint32_t max_triangles) {
  uint64_t gates = 6 * uint64_t(max_triangles);
  TraversalStorage s;
  s.tri_done = arena.alloc<uint8_t>(max_triangles);
  s.known = arena.alloc<uint8_t>(vertex_count);
  s.queue = arena.alloc<uint32_t>(gates + 1);
  s.wait_head = arena.alloc<uint32_t>(vertex_count);
  s.wait_gate = arena.alloc<uint32_t>(gates);
  s.wait_next = arena.alloc<uint32_t>(gates);
  return s;
}

}  // namespace dmc
