# A tiny downstream project: generates the kernels of its own link table (walker.toml) with
# bipedlqr_generate_kernels from an installed/out-of-tree bipedgen and compiles them warning-free.
# Configure with -DBIPEDLQR_CMAKE_DIR=<bipedlqr>/cmake -DBIPEDGEN_EXECUTABLE=<path to bipedgen>, or
# with neither to use the installed package (find_package(bipedlqr), e.g. -DCMAKE_PREFIX_PATH=<prefix>).
# Driven by run_consumer.cmake (ctest generator.consumer*).
cmake_minimum_required(VERSION 3.20)
project(bipedlqr_consumer LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
add_compile_options(-Wall -Wextra -Werror)

if(BIPEDLQR_CMAKE_DIR)
  include(${BIPEDLQR_CMAKE_DIR}/BipedlqrGenerate.cmake)
else()
  # The installed package: bipedlqr::bipedgen and bipedlqr_generate_kernels.
  find_package(bipedlqr 0.2 REQUIRED)
endif()

# The full models of both support phases only: generated/walker/{right,left}_ssp.{h,cpp}, registry.
bipedlqr_generate_kernels(kernels MODEL ${CMAKE_CURRENT_SOURCE_DIR}/walker.toml SINGLE_JOINT_VARIANTS OFF)
add_executable(walker_consumer main.cpp)
target_link_libraries(walker_consumer PRIVATE kernels)

# Every single-joint free and locked variant too (2 coordinates per phase leave 1), into a relative
# OUTPUT_DIR. A separate executable: both registries define bipedlqr::generated::walker::model().
bipedlqr_generate_kernels(kernels_all MODEL ${CMAKE_CURRENT_SOURCE_DIR}/walker.toml OUTPUT_DIR all/walker)
add_executable(walker_all_variants all_variants.cpp)
target_link_libraries(walker_all_variants PRIVATE kernels_all)
