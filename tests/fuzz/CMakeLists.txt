# Fuzzing (issue 5).
#
# Always built: the corpus replay drivers (plain executables, no libFuzzer)
# that run every saved input in tests/fuzz/corpus/<target>/ under CTest, so
# every crash ever found stays fixed; and the robustness tests (golden
# streams, malformed streams and glTF files, decoder limits).
#
# With -DDMC_FUZZ=ON (clang only) also the libFuzzer targets, built against
# instrumented copies of the libraries (compiled with -DDMC_FUZZING_SKIP_CRC
# so that mutations reach the section decoders):
#
#   CC=clang CXX=clang++ cmake -S . -B /tmp/fuzz-build -DDMC_FUZZ=ON
#   cmake --build /tmp/fuzz-build --target dmc_fuzzers
#   /tmp/fuzz-build/tests/fuzz/fuzz_decode -dict=tests/fuzz/dmc.dict \
#       /tmp/fuzz-corpus/decode tests/fuzz/corpus/decode
#
# See tests/fuzz/README.md.
option(DMC_FUZZ "Build the libFuzzer targets (needs clang)" OFF)

set(DMC_FUZZ_NAMES decode roundtrip gltf)
set(DMC_FUZZ_CORPUS_DIR ${CMAKE_CURRENT_SOURCE_DIR}/corpus)

# Replay drivers: the harness compiled with the build's normal flags (and its
# sanitizers under DMC_SANITIZE) around a main() that feeds it files.
foreach(name ${DMC_FUZZ_NAMES})
  add_executable(fuzz_${name}_replay fuzz_${name}.cpp replay_main.cpp)
  target_include_directories(fuzz_${name}_replay PRIVATE ${CMAKE_SOURCE_DIR}/libdmc/src
                             ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/../robustness)
  target_link_libraries(fuzz_${name}_replay PRIVATE dmc_gltf)
  add_test(NAME fuzz_corpus_${name}
           COMMAND fuzz_${name}_replay ${DMC_FUZZ_CORPUS_DIR}/${name})
  set_tests_properties(fuzz_corpus_${name} PROPERTIES TIMEOUT 300 LABELS "fuzz-corpus")
endforeach()

# Golden, malformed and limits tests.
add_executable(dmc_robustness_tests
  ${CMAKE_CURRENT_SOURCE_DIR}/../robustness/golden_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/../robustness/malformed_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/../robustness/limits_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/../robustness/malformed_gltf_test.cpp)
target_include_directories(dmc_robustness_tests PRIVATE ${CMAKE_SOURCE_DIR}/libdmc/src
                           ${CMAKE_CURRENT_SOURCE_DIR}/.. ${CMAKE_CURRENT_SOURCE_DIR}/../robustness
                           ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dmc_robustness_tests PRIVATE dmc_gltf GTest::gtest_main)
target_compile_definitions(dmc_robustness_tests PRIVATE
  DMC_TESTS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/.."
  DMC_CLI="$<TARGET_FILE:dmc>")
add_dependencies(dmc_robustness_tests dmc)
gtest_discover_tests(dmc_robustness_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

# Writes tests/malformed/ (run by hand when the set changes; the files are
# frozen once committed).
add_executable(dmc_make_malformed EXCLUDE_FROM_ALL ${CMAKE_CURRENT_SOURCE_DIR}/../robustness/make_malformed.cpp)
target_include_directories(dmc_make_malformed PRIVATE ${CMAKE_SOURCE_DIR}/libdmc/src
                           ${CMAKE_CURRENT_SOURCE_DIR}/../robustness)
target_link_libraries(dmc_make_malformed PRIVATE dmc_gltf)
# Writes tests/malformed/v2.0/ (the 2.0 corpus; frozen the same way).
add_executable(dmc_make_malformed2 EXCLUDE_FROM_ALL ${CMAKE_CURRENT_SOURCE_DIR}/../robustness/make_malformed2.cpp)
target_include_directories(dmc_make_malformed2 PRIVATE ${CMAKE_SOURCE_DIR}/libdmc/src
                           ${CMAKE_CURRENT_SOURCE_DIR}/../robustness)
target_link_libraries(dmc_make_malformed2 PRIVATE dmc_gltf)

if(NOT DMC_FUZZ)
  return()
endif()

if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "DMC_FUZZ needs clang (libFuzzer): CC=clang CXX=clang++ cmake -DDMC_FUZZ=ON ...")
endif()

# Instrumentation for everything the fuzzers reach. _GLIBCXX_ASSERTIONS makes
# std::vector::operator[] and friends bounds-checked; -UNDEBUG keeps asserts.
set(DMC_FUZZ_FLAGS -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
    -fno-omit-frame-pointer -g -UNDEBUG -D_GLIBCXX_ASSERTIONS)
set(DMC_FUZZ_DEFINES DMC_FUZZING_SKIP_CRC DMC_FUZZING_CHECKS)

# An instrumented copy of library |original|, linking the copies of the dmc
# libraries it links.
function(dmc_fuzz_clone original)
  set(copy ${original}_fuzz)
  get_target_property(sources ${original} SOURCES)
  get_target_property(dir ${original} SOURCE_DIR)
  set(abs)
  foreach(s ${sources})
    if(IS_ABSOLUTE ${s})
      list(APPEND abs ${s})
    else()
      list(APPEND abs ${dir}/${s})
    endif()
  endforeach()
  add_library(${copy} STATIC ${abs} ${ARGN})
  foreach(prop INCLUDE_DIRECTORIES COMPILE_OPTIONS COMPILE_DEFINITIONS)
    get_target_property(v ${original} ${prop})
    if(v)
      set_property(TARGET ${copy} PROPERTY ${prop} ${v})
    endif()
  endforeach()
  foreach(prop INTERFACE_INCLUDE_DIRECTORIES INTERFACE_COMPILE_DEFINITIONS)
    get_target_property(v ${original} ${prop})
    if(v)
      set_property(TARGET ${copy} PROPERTY ${prop} ${v})
    endif()
  endforeach()
  get_target_property(links ${original} LINK_LIBRARIES)
  set(mapped)
  if(links)
    foreach(l ${links})
      if(l MATCHES "^dmc_")
        list(APPEND mapped ${l}_fuzz)
      elseif(l STREQUAL "TinyGLTF::TinyGLTF")
        # Compiled in from the header instead (tinygltf_impl.cpp), instrumented.
      else()
        # Imported targets are visible only where they were found.
        if(l MATCHES "^([A-Za-z0-9_]+)::" AND NOT TARGET ${l})
          find_package(${CMAKE_MATCH_1} QUIET)
          if(NOT TARGET ${l})
            message(FATAL_ERROR "DMC_FUZZ: cannot find ${l} for ${copy}")
          endif()
        endif()
        list(APPEND mapped ${l})
      endif()
    endforeach()
  endif()
  target_link_libraries(${copy} PUBLIC ${mapped})
  target_compile_options(${copy} PRIVATE ${DMC_FUZZ_FLAGS})
  target_compile_definitions(${copy} PUBLIC ${DMC_FUZZ_DEFINES})
endfunction()

dmc_fuzz_clone(dmc_decoder)
dmc_fuzz_clone(dmc_encoder)
dmc_fuzz_clone(dmc_gltf ${CMAKE_CURRENT_SOURCE_DIR}/tinygltf_impl.cpp)

add_custom_target(dmc_fuzzers)
foreach(name ${DMC_FUZZ_NAMES})
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_include_directories(fuzz_${name} PRIVATE ${CMAKE_SOURCE_DIR}/libdmc/src ${CMAKE_CURRENT_SOURCE_DIR}
                             ${CMAKE_CURRENT_SOURCE_DIR}/../robustness)
  target_link_libraries(fuzz_${name} PRIVATE dmc_gltf_fuzz)
  target_compile_options(fuzz_${name} PRIVATE ${DMC_FUZZ_FLAGS})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  add_dependencies(dmc_fuzzers fuzz_${name})
endforeach()

# Writes seed inputs for the fuzzers (see README.md).
add_executable(fuzz_make_seeds make_seeds.cpp)
target_include_directories(fuzz_make_seeds PRIVATE ${CMAKE_SOURCE_DIR}/libdmc/src ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fuzz_make_seeds PRIVATE dmc_gltf_fuzz)
target_compile_options(fuzz_make_seeds PRIVATE ${DMC_FUZZ_FLAGS})
target_link_options(fuzz_make_seeds PRIVATE -fsanitize=address,undefined)
