find_package(CLI11 REQUIRED)
add_executable(dmc main.cpp commands.cpp bench.cpp)
target_link_libraries(dmc PRIVATE dmc_gltf CLI11::CLI11)
