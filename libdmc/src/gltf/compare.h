// Error of a candidate file's morph targets against the original, in the
// units of the original's POSITION accessor (before node transforms).
//
// Tools change more than the target values: Draco splits and reorders
// vertices, gltfpack merges identical vertices, merges meshes, renumbers
// meshes and nodes, drops names and quantises positions to integers with a
// node transform that dequantises them (KHR_mesh_quantization). So:
// - both files are placed in a space they share (the world, through the node
//   transforms; for a skinned mesh, whose node transform viewers ignore,
//   joint 0's rest transform times its inverse bind matrix, where gltfpack
//   puts its dequantisation) and the candidate is mapped back into the
//   original's POSITION units;
// - each original primitive is compared with the candidate primitive of the
//   same target count whose vertices follow its trajectories best (names and
//   indices decide between equally good ones);
// - where the candidate has the original's vertex count and triangle list,
//   vertices pair by index; otherwise each original vertex is paired with the
//   candidate vertex whose trajectory (base and every target) is closest, so
//   merged or split duplicates cost nothing when their trajectories are exact.
#pragma once

#include <string>
#include <vector>

#include "morph_file.h"

namespace dmc {
namespace gltf {

struct TargetError {
  uint32_t index = 0;
  std::string name;            // mesh.extras.targetNames, if any
  double rms = 0, max = 0;     // error of the displacement (what the target adds at weight 1)
  double max_frame = 0;        // error of base + target at weight 1, as a viewer shows it
  double max_displacement = 0; // largest displacement of the target in the original
  double max_relative() const; // max / max_displacement; NaN for a target that does not move
};

struct PrimitiveComparison {
  int mesh = 0, primitive = 0;                      // in the original
  int candidate_mesh = -1, candidate_primitive = -1;
  std::string name;                                 // the original mesh's name
  uint32_t vertices = 0, frames = 0;                // vertices drawn and compared; frames = targets + 1
  FrameError error;                                 // KG over the frames; error.max_error over every frame
  double base_max_error = 0;
  bool reordered = false;                           // vertices paired by trajectory, not by index
  std::vector<TargetError> targets;
  // The target with the largest relative error (-1 if none moves).
  int worst_target() const;
};

struct Comparison {
  FrameError error;            // summed over primitives; error.max_error is the file's max error
  uint32_t vertices = 0;       // original vertices compared
  uint32_t frames = 0;         // largest frame count
  uint64_t vertex_frames = 0;  // sum of V x F over the original primitives
  uint32_t primitives = 0;
  bool reordered = false;      // some primitive needed trajectory matching
  double base_max_error = 0;
  std::vector<PrimitiveComparison> per_primitive;
  // Index into per_primitive of the primitive holding the target with the
  // largest relative error (-1 if no target moves).
  int worst_primitive() const;
};

// The comparison of two documents (the candidate may be dmc, Draco, meshopt
// or plain), with names and skins taken into account.
Status compare_documents(const Document& original, const Document& candidate, Comparison* out);

// The same from frames alone: MorphFrames::transform places each primitive.
Status compare_frames(const std::vector<MorphFrames>& original, const std::vector<MorphFrames>& candidate,
                      Comparison* out);

// What an encoder needs to check an absolute bound: per original morph
// primitive, the largest error of every target, in POSITION units.
struct TargetMaxErrors {
  int mesh = 0, primitive = 0;
  double base = 0;                  // largest base position error
  std::vector<double> displacement; // per target: TargetError::max
  std::vector<double> frame;        // per target: TargetError::max_frame
};
Status target_max_errors(const Document& original, const Document& candidate, std::vector<TargetMaxErrors>* out);

}  // namespace gltf
}  // namespace dmc
