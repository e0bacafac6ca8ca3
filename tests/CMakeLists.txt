find_package(GTest REQUIRED)
include(GoogleTest)

set(DMC_SHARED_DATA "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH
    "Directory with the standard datasets (tests using it skip when absent)")

add_executable(dmc_tests
  unit/range_coder_test.cpp
  unit/pca_test.cpp
  unit/codec_test.cpp
  unit/topology_test.cpp
  unit/stream_test.cpp
  unit/gltf_test.cpp
  unit/dataset_test.cpp
  unit/file_options_test.cpp
  unit/reconstruct_test.cpp
  unit/whole_file_test.cpp
  unit/base_offset_test.cpp
  unit/compare_test.cpp)
target_include_directories(dmc_tests PRIVATE ${CMAKE_SOURCE_DIR}/libdmc/src ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dmc_tests PRIVATE dmc_gltf GTest::gtest_main)
target_compile_definitions(dmc_tests PRIVATE
  DMC_SAMPLES_DIR="${CMAKE_SOURCE_DIR}/samples"
  DMC_SHARED_DATA_DIR="${DMC_SHARED_DATA}"
  DMC_CLI="$<TARGET_FILE:dmc>")
add_dependencies(dmc_tests dmc)
gtest_discover_tests(dmc_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
add_subdirectory(fuzz)

add_test(NAME ReferenceDecoder.MatchesBitForBit
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/reference_decoder_test.sh $<TARGET_FILE:dmc>
                 ${CMAKE_SOURCE_DIR}/samples ${CMAKE_SOURCE_DIR}/tools)
set_tests_properties(ReferenceDecoder.MatchesBitForBit PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)

add_test(NAME Validator.AllOutputsPass
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/validate_outputs.sh $<TARGET_FILE:dmc>
                 ${CMAKE_SOURCE_DIR}/samples ${DMC_SHARED_DATA})
set_tests_properties(Validator.AllOutputsPass PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
