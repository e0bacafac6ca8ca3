// Synthetic animated meshes for tests: small, deterministic, and shaped to
// exercise the traversal's corner cases.
#pragma once

#include <cmath>
#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include "dmc/dmc_encode.h"

namespace dmc {
namespace test {

// A (nx+1) x (ny+1) vertex grid, two triangles per cell, offset by |first|.
inline void add_grid(MorphPrimitive& m, int nx, int ny, float x0, float z0) {
  uint32_t first = m.vertex_count;
  for (int y = 0; y <= ny; ++y)
    for (int x = 0; x <= nx; ++x) {
      m.base.push_back(x0 + 0.1f * x);
      m.base.push_back(0.0f);
      m.base.push_back(z0 + 0.1f * y);
    }
  m.vertex_count += uint32_t((nx + 1) * (ny + 1));
  for (int y = 0; y < ny; ++y)
    for (int x = 0; x < nx; ++x) {
      uint32_t a = first + uint32_t(y * (nx + 1) + x), b = a + 1, c = a + uint32_t(nx + 1), d = c + 1;
      m.indices.insert(m.indices.end(), {a, c, b, b, c, d});
    }
}

// Fills |targets| with a smooth wave motion over |frames| - 1 targets.
inline void animate(MorphPrimitive& m, int frames, float amplitude = 0.05f) {
  const uint32_t V = m.vertex_count;
  m.targets.assign(size_t(frames - 1) * V * 3, 0.0f);
  for (int f = 1; f < frames; ++f)
    for (uint32_t v = 0; v < V; ++v) {
      const float* p = &m.base[3 * v];
      float t = float(f) / float(frames);
      float* d = &m.targets[(size_t(f - 1) * V + v) * 3];
      d[0] = amplitude * std::sin(6.28f * t + 3 * p[2]);
      d[1] = amplitude * 2 * std::sin(6.28f * t + 4 * p[0]) * std::cos(3 * p[2] - 6.28f * t);
      d[2] = amplitude * 0.5f * std::cos(6.28f * 2 * t + p[0]);
    }
}

inline MorphPrimitive wave_grid(int n = 12, int frames = 20) {
  MorphPrimitive m;
  add_grid(m, n, n, 0, 0);
  animate(m, frames);
  return m;
}

inline std::vector<uint8_t> read_bytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::vector<uint8_t>((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

inline bool file_exists(const std::string& path) { return std::ifstream(path).good(); }

}  // namespace test
}  // namespace dmc
