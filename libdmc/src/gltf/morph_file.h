// glTF glue for the codec: finds morph primitives, reads their frames as a
// viewer would see them (Draco and dmc streams decoded), and expands dmc
// streams back into plain float32 targets.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "base_mesh.h"
#include "document.h"
#include "dmc/dmc_encode.h"

namespace dmc {
namespace gltf {

constexpr const char* kExtension = "DMC_mesh_morph_compression";
constexpr const char* kDraco = "KHR_draco_mesh_compression";

// Target attributes a dmc stream may carry, and the extension key of each
// extra one ("bufferView" is POSITION).
extern const char* const kTargetSemantics[3];  // POSITION, NORMAL, TANGENT

std::string where(int mesh, int primitive);
bool has_position_targets(const Json& primitive);
bool is_compressed(const Json& primitive);

// T x V x 3 values of one target attribute (zeros for targets without it);
// false in |present| and nothing in |out| if no target has it.
Status read_target_attribute(const Document& doc, const Json& primitive, const std::string& semantic,
                             uint32_t vertex_count, std::vector<float>* out, bool* present);

// The bufferViews of the streams carrying |semantic|'s targets, in target
// order (a long animation is split into chunks of consecutive targets);
// empty if there is none.
std::vector<int> stream_views(const Json& primitive, const std::string& semantic);

// The first of them, or -1.
int stream_view(const Json& primitive, const std::string& semantic);

// Decodes every chunk of |semantic| into T x V x 3 floats.
Status decode_streams(const Document& doc, const Json& primitive, const std::string& semantic,
                      const std::vector<uint32_t>& triangles, const std::vector<float>& base, uint32_t vertex_count,
                      uint32_t target_count, std::vector<float>* out);

// Decodes one stream into |out|, target_count x vertex_count x 3 floats.
Status decode_stream(const uint8_t* data, size_t size, const std::vector<uint32_t>& triangles,
                     const std::vector<float>& base, uint32_t vertex_count, uint32_t target_count, float* out);

// A node's local transform (matrix, or translation, rotation and scale),
// column-major into m[16]; missing or malformed parts are the identity's.
void node_local_matrix(const Json& node, double* m);

// Points a target accessor at V x 3 floats: a sparse accessor (zeros
// implied) where few vertices move, a plain bufferView otherwise.
void set_target_data(Document* doc, Json& accessor, const float* data, uint32_t vertex_count);

// Sets an accessor's min/max to the exact bounds of V x 3 floats.
void set_bounds(Json& accessor, const float* data, uint32_t vertex_count);

template <typename F>
Status for_each_primitive(const Json& root, F&& f) {
  const Json& meshes = member(root, "meshes");
  for (size_t m = 0; m < meshes.size(); ++m) {
    const Json& prims = member(meshes[m], "primitives");
    for (size_t p = 0; p < prims.size(); ++p) {
      Status st = f(int(m), int(p), prims[p]);
      if (!st.ok) return st;
    }
  }
  return Status::Ok();
}

// Replaces every dmc stream by plain float32 target data and removes the
// extension; with |expand_draco| also Draco-compressed base meshes, leaving
// a file any glTF viewer loads.
Status decode_document(Document* doc, bool expand_draco = true);

struct StreamRef {
  int mesh = 0, primitive = 0;
  std::string semantic;  // target attribute it carries
  uint32_t chunk = 0;    // index among the streams of that attribute
  const uint8_t* data = nullptr;
  size_t size = 0;
};
Status find_streams(const Document& doc, std::vector<StreamRef>* out);

// The frames of every primitive with POSITION targets, as a viewer shows
// them: base positions (Draco-decoded where compressed), triangles and
// POSITION displacements (dmc-decoded where compressed), in the file's
// vertex order, and the node transform that places the mesh.
struct MorphFrames {
  int mesh = 0, primitive = 0;
  uint32_t vertex_count = 0, target_count = 0;
  std::vector<float> base;     // V x 3
  std::vector<float> targets;  // T x V x 3
  std::vector<uint32_t> triangles;
  double transform[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};  // column-major
};
Status extract_frames(const Document& doc, std::vector<MorphFrames>* out);

}  // namespace gltf
}  // namespace dmc
