// A glTF asset held as its JSON document plus the bytes of its buffers.
// Files are read by tinygltf (GLB or .gltf, embedded or external buffers and
// images); edits happen on the JSON so that everything dmc does not touch is
// written back as it was.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "dmc/dmc_encode.h"

namespace dmc {
namespace gltf {

using Json = nlohmann::json;

struct Document {
  Json json;
  std::vector<std::vector<uint8_t>> buffers;     // data of buffers[i]
  std::map<int, std::vector<uint8_t>> uri_images;  // bytes of images given by uri
  std::map<int, std::string> uri_image_mime;
  bool from_glb = false;
  uint64_t file_bytes = 0;  // with a .gltf's external buffers and images
  uint64_t json_bytes = 0;  // JSON chunk of a GLB (padding included), or the whole .gltf
};

Status load_document(const std::string& path, Document* doc);

// The same from the bytes of a GLB or .gltf file; external files are
// resolved against |dir|.
Status parse_document(std::vector<uint8_t> file, const std::string& dir, Document* doc);

// obj[key] if obj is an object holding key, else an empty JSON array: lets
// callers walk optional parts of a document without copying them.
const Json& member(const Json& obj, const char* key);

// Writes |doc| as a single-buffer GLB (or .gltf with an embedded buffer when
// |path| ends in .gltf): bufferViews nothing references are dropped, the
// rest are packed into one buffer, and images given by uri are embedded
// byte for byte. Written to a temporary file and renamed, so a failure never
// leaves a partial output.
Status save_document(const Document& doc, const std::string& path);

// The same bytes save_document would write to |path|.
// Keeps only the bytes some bufferView still refers to, in one buffer: the
// encoder's way to free input data it has read and will not write back.
Status compact_buffers(Document* doc);

Status serialise_document(const Document& doc, bool glb, std::vector<uint8_t>* out);

// Bytes of bufferView |index|, bounds-checked.
Status buffer_view_bytes(const Document& doc, int index, const uint8_t** data, size_t* size);

// Appends |bytes| as a new bufferView on buffer 0; returns its index.
int add_buffer_view(Document* doc, const std::vector<uint8_t>& bytes);

// Visits every reference to an accessor (core glTF, EXT_mesh_gpu_instancing).
void for_each_accessor_ref(Json& root, const std::function<void(Json&)>& f);

// Removes accessors nothing references any more and renumbers the rest.
void drop_unreferenced_accessors(Json& root);

// Declares an extension in extensionsUsed (and extensionsRequired).
void declare_extension(Json* root, const std::string& name, bool required);
// Removes an extension from both lists if no object uses it any more.
void drop_extension_if_unused(Json* root, const std::string& name);

Status write_file_atomic(const std::string& path, const std::vector<uint8_t>& bytes);

}  // namespace gltf
}  // namespace dmc
