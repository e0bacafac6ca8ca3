// Error of a candidate file's animation against the original, in world
// space, whatever the candidate did to vertex order: Draco and gltfpack
// reorder and split vertices, so vertices are matched by trajectory.
#pragma once

#include <vector>

#include "morph_file.h"

namespace dmc {
namespace gltf {

struct Comparison {
  FrameError error;        // summed over matched primitives
  uint32_t vertices = 0;   // original vertices compared
  uint32_t frames = 0;     // largest frame count
  uint64_t vertex_frames = 0;  // sum of V x F over the original primitives
  uint32_t primitives = 0;
  bool reordered = false;  // some primitive needed trajectory matching
};

Status compare_frames(const std::vector<MorphFrames>& original, const std::vector<MorphFrames>& candidate,
                      Comparison* out);

}  // namespace gltf
}  // namespace dmc
