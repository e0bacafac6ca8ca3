// glTF glue for the codec: finds the morph primitives of a document, encodes
// them into DMC_mesh_morph_compression streams, and expands such streams
// back into plain float32 targets.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "document.h"
#include "dmc/dmc_encode.h"

namespace dmc {
namespace gltf {

constexpr const char* kExtension = "DMC_mesh_morph_compression";

struct PrimitiveReport {
  int mesh = 0, primitive = 0;
  EncodeStats stats;
};

struct EncodeReport {
  std::vector<PrimitiveReport> primitives;
  std::vector<std::string> notes;  // primitives left as they were, and why
};

Status encode_document(Document* doc, const EncodeOptions& options, EncodeReport* report);

// Replaces every dmc stream by plain float32 target data and removes the
// extension, leaving a file any glTF viewer loads.
Status decode_document(Document* doc);

struct StreamRef {
  int mesh = 0, primitive = 0;
  const uint8_t* data = nullptr;
  size_t size = 0;
};
Status find_streams(const Document& doc, std::vector<StreamRef>* out);

// The frames of every primitive with POSITION targets, as a viewer would
// show them (dmc streams decoded in memory).
struct MorphFrames {
  int mesh = 0, primitive = 0;
  uint32_t vertex_count = 0, target_count = 0;
  std::vector<float> base;     // V x 3
  std::vector<float> targets;  // T x V x 3
};
Status extract_frames(const Document& doc, std::vector<MorphFrames>* out);

}  // namespace gltf
}  // namespace dmc
