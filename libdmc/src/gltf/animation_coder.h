// Animation data made small for delivery, without any extension a loader
// would need: constant tracks reduced to one key (exactly), rotations as
// normalised 16-bit integers, and so are weights within [-1, 1] (core glTF
// allows both), other values rounded to 16 significant bits,
// so that the transport's compression (brotli, gzip) finds their
// repetition. A rotation component or weight moves by at most 1/65534, any
// other value by 2^-17 of itself.
#pragma once

#include <cstdint>

#include "document.h"

namespace dmc {
namespace gltf {

struct AnimationReport {
  uint32_t constant_tracks = 0;   // reduced to one key
  uint32_t integer_tracks = 0;    // rotations and weights as normalised 16-bit integers
  uint32_t rounded_tracks = 0;    // values rounded to 16 significant bits
  uint64_t bytes_before = 0, bytes_after = 0;  // of the sampler data rewritten
};

// Rewrites the samplers of every animation whose output accessor only that
// sampler uses (LINEAR and STEP; CUBICSPLINE tangents are left as they are).
void compact_animations(Document* doc, AnimationReport* report);

}  // namespace gltf
}  // namespace dmc
