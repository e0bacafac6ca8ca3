cmake_minimum_required(VERSION 3.16)
project(dmc VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(DMC_BUILD_TOOLS "Build the encoder, glTF glue and the dmc command" ON)
option(DMC_BUILD_TESTS "Build the tests" ON)
option(DMC_BUILD_BENCHMARKS "Build the Google Benchmark suite" OFF)
option(DMC_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

# Bit-identical decoding on every platform: no contraction of a * b + c into
# fused multiply-adds, no fast-math.
add_compile_options(-ffp-contract=off -Wall -Wextra)
if(DMC_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

add_subdirectory(libdmc)
if(DMC_BUILD_TOOLS)
  add_subdirectory(converter)
endif()
if(DMC_BUILD_TESTS AND DMC_BUILD_TOOLS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(DMC_BUILD_TOOLS)
  find_package(nlohmann_json 3 REQUIRED)
  add_executable(make_samples tools/make_samples.cpp)
  target_link_libraries(make_samples PRIVATE nlohmann_json::nlohmann_json)
endif()
