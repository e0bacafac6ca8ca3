// A primitive's base mesh (vertex attributes and triangles) as plain arrays,
// read from accessors or from KHR_draco_mesh_compression, and written with
// Draco. The dmc stream is coded against the base exactly as a Draco decoder
// gives it back: in its vertex order, with its triangles and positions.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "document.h"

namespace dmc {
namespace gltf {

struct VertexAttribute {
  std::string semantic;     // POSITION, NORMAL, TEXCOORD_0, JOINTS_0, ...
  int components = 0;       // 1..4
  int component_type = 0;   // glTF componentType of the data
  bool normalized = false;
  std::vector<double> values;  // V x components, integer types held exactly
};

struct BaseMesh {
  uint32_t vertex_count = 0;
  std::vector<uint32_t> triangles;  // 3 per triangle
  std::vector<VertexAttribute> attributes;

  const VertexAttribute* find(const std::string& semantic) const;
  std::vector<float> positions() const;  // V x 3
};

// Makes an accessor (without its data) describe |a| over |vertex_count|
// vertices: component type, normalization, type, count, and min/max where the
// accessor had them or the attribute is POSITION. No bufferView, byteOffset
// or sparse data are left. False for an attribute of more than 4 components.
bool describe_attribute(Json& accessor, const std::string& semantic, const VertexAttribute& a,
                        uint32_t vertex_count);

// From a primitive's accessors, or by decoding its KHR_draco_mesh_compression
// buffer. Point and line primitives have no triangles.
Status read_base_mesh(const Document& doc, const Json& primitive, BaseMesh* out);

struct DracoSettings {
  int position_bits = 14;
  int normal_bits = 8;  // gltfpack's default precision for normals and tangents
  int texcoord_bits = 12;
  int color_bits = 10;
  int generic_bits = 0;  // other float attributes: 0 keeps them lossless
  // Float WEIGHTS_n as normalised integers of 8 or 16 bits (gltfpack's
  // default is 8); 0 keeps them as floats.
  int weight_bits = 8;
  int encode_speed = 0, decode_speed = 5;
  bool valence = true;  // Edgebreaker submethod: valence (smaller) or standard
};

struct DracoResult {
  std::vector<uint8_t> bytes;
  Json attribute_ids;         // semantic -> Draco unique id, for the extension
  BaseMesh decoded;           // what a Draco decoder produces from |bytes|
  std::vector<uint32_t> source;  // decoded vertex -> vertex of the input
};

// Edgebreaker-encodes |mesh|, decodes the result and maps its vertices back
// to the input's (Draco reorders vertices, splits non-manifold ones and drops
// unreferenced ones).
Status encode_draco(const BaseMesh& mesh, const DracoSettings& settings, DracoResult* out);

// The bytes encode_draco would produce, without decoding or mapping them
// back (for choosing settings). Input checked as by encode_draco.
Status draco_size(const BaseMesh& mesh, const DracoSettings& settings, size_t* bytes);

// Decodes a Draco buffer whose attributes the map |ids| names.
Status decode_draco(const uint8_t* data, size_t size, const Json& ids, BaseMesh* out);

// Largest extent of the positions' bounding box (Draco's quantisation range).
double position_range(const BaseMesh& mesh);

}  // namespace gltf
}  // namespace dmc
