// tinygltf compiled from its header into the fuzz build, so that the
// fuzzers instrument (and AddressSanitizer checks) the glTF parser as well;
// the normal build links Debian's libtinygltf instead.
#define TINYGLTF_IMPLEMENTATION
#include <tiny_gltf.h>
