# The decoder: dependency-free, no exceptions, embeddable (and built to WASM).
add_library(dmc_decoder STATIC
  src/common/crc32.cpp
  src/common/mesh_adjacency.cpp
  src/common/reconstruct.cpp
  src/common/stream_header.cpp
  src/common/traversal.cpp
  src/decode/decoder.cpp)
target_include_directories(dmc_decoder PUBLIC include)
target_compile_options(dmc_decoder PRIVATE -fno-exceptions -fno-rtti)

if(DMC_BUILD_TOOLS)
  find_package(Eigen3 3.3 REQUIRED NO_MODULE)
  find_package(Threads REQUIRED)
  # The encoder links the decoder to check its own output.
  add_library(dmc_encoder STATIC
    src/common/bit_cost.cpp
    src/encode/basis_coder.cpp
    src/encode/encoder.cpp
    src/encode/feature_fit.cpp
    src/encode/gate_cost.cpp
    src/encode/gate_select.cpp
    src/encode/pca.cpp
    src/encode/problem.cpp
    src/encode/stream_writer.cpp)
  target_include_directories(dmc_encoder PUBLIC include)
  target_link_libraries(dmc_encoder PUBLIC dmc_decoder Eigen3::Eigen Threads::Threads)
endif()

if(DMC_BUILD_TOOLS)
  find_package(TinyGLTF REQUIRED)
  find_package(draco REQUIRED)
  find_package(meshoptimizer REQUIRED)
  find_package(nlohmann_json 3 REQUIRED)
  # glTF glue: kept at the edge, never linked into the decoder.
  add_library(dmc_gltf STATIC
    src/gltf/accessor.cpp
    src/gltf/base_mesh.cpp
    src/gltf/compare.cpp
    src/gltf/document.cpp
    src/gltf/encode_file.cpp
    src/gltf/meshopt_input.cpp
    src/gltf/morph_kind.cpp
    src/gltf/animation_coder.cpp
    src/gltf/morph_file.cpp)
  target_include_directories(dmc_gltf PUBLIC src /usr/include/stb)
  target_link_libraries(dmc_gltf PUBLIC dmc_encoder TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json draco::draco
                        meshoptimizer::meshoptimizer)
endif()
