// Reading glTF accessors into plain arrays, with every offset, stride and
// count checked against the bytes that hold them.
#pragma once

#include <cstdint>
#include <vector>

#include "document.h"

namespace dmc {
namespace gltf {

struct AccessorInfo {
  int64_t count = 0;
  int components = 0;     // 1 (SCALAR) .. 16 (MAT4)
  int component_type = 0; // 5120..5126
  bool normalized = false;
  bool has_data = false;  // bufferView or sparse present
};

Status accessor_info(const Document& doc, int index, AccessorInfo* info);

// Reads accessor |index| as floats (normalized integers are scaled as glTF
// defines); |components| must match the accessor type.
Status read_floats(const Document& doc, int index, int components, std::vector<float>* out);

// Reads accessor values as stored: integers exactly, normalized or not.
Status read_raw_values(const Document& doc, int index, int components, std::vector<double>* out);

// Reads an index accessor (unsigned byte, short or int).
Status read_indices(const Document& doc, int index, std::vector<uint32_t>* out);

// The triangle list of a primitive: its indices (or 0..count-1), with strips
// and fans unrolled; point and line modes have no triangles.
Status primitive_triangles(const Document& doc, const Json& primitive, uint32_t vertex_count,
                           std::vector<uint32_t>* out);

}  // namespace gltf
}  // namespace dmc
