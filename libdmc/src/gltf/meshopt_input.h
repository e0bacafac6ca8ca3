// Reading files written by gltfpack and other meshopt encoders: the
// EXT_meshopt_compression (and KHR_meshopt_compression) bufferViews of a
// GLB are decoded up front, so the rest of dmc sees a plain document and
// one tool measures dmc and its peers alike.
#pragma once

#include <string>
#include <vector>

#include "document.h"

namespace dmc {
namespace gltf {

constexpr const char* kMeshopt = "EXT_meshopt_compression";
// The key that marks a bufferView expand_meshopt decoded: its value names
// the extension, whose object the view keeps, pointing at the compressed
// bytes. Saving writes those back (and not the decoded ones) for every such
// view still referenced, so that what dmc does not recompress stays
// compressed.
constexpr const char* kMeshoptDecoded = "dmc:meshoptDecoded";
bool is_meshopt_view(const Json& view);

// If the GLB |file| uses meshopt compression, rewrites it (JSON and BIN) so
// that every compressed bufferView holds its decoded bytes (and is marked
// as above) and the fallback buffers are gone. Leaves other files untouched.
Status expand_meshopt(std::vector<uint8_t>* file);

// Codes |count| elements of |stride| bytes as an EXT_meshopt_compression
// bufferView of |mode| ATTRIBUTES or INDICES (version 0, which every
// decoder of the extension reads).
Status encode_meshopt(const uint8_t* data, size_t count, size_t stride, const std::string& mode,
                      std::vector<uint8_t>* out);

}  // namespace gltf
}  // namespace dmc
