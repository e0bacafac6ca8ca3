// Frame sequences and blendshapes: the two ways glTF files use morph
// targets, told apart by how the file's animations drive the weights.
#pragma once

#include "document.h"

namespace dmc {
namespace gltf {

enum class MorphKind {
  // Each target is one frame of an animation: the clip steps through them
  // one at a time (at most one non-zero weight at every key, LINEAR or STEP).
  kFrameSequence,
  // Targets are mixed by weights (keys with several non-zero weights), or
  // driven by application code (no clip, or only constant tracks): each
  // target is an independent shape with a fidelity of its own.
  kBlendshapes,
};

// The kind of mesh |mesh|'s targets, from every weights channel that
// animates a node showing that mesh.
MorphKind morph_kind(const Document& doc, int mesh);

const char* morph_kind_name(MorphKind k);

}  // namespace gltf
}  // namespace dmc
