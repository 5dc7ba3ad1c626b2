cmake_minimum_required(VERSION 3.25)
project(rtmesh VERSION 0.1.0 LANGUAGES C CXX)

# Options are on when rtmesh is the top-level project, off when it is embedded.
option(RTMESH_BUILD_TESTS "Build the test suite" ${PROJECT_IS_TOP_LEVEL})
option(RTMESH_BUILD_BENCHMARKS "Build the benchmarks (not run by ctest)" ${PROJECT_IS_TOP_LEVEL})
option(RTMESH_BUILD_SAMPLES "Build the rtmesh CLI and samples" ${PROJECT_IS_TOP_LEVEL})
option(RTMESH_SANITIZE "Sanitizers: address,undefined or thread (empty: none)" "")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

# Warnings live on an interface target so dependencies' headers are not affected.
add_library(rtmesh_warnings INTERFACE)
target_compile_options(rtmesh_warnings INTERFACE -Wall -Wextra -Wpedantic)

if(RTMESH_SANITIZE)
  add_compile_options(-fsanitize=${RTMESH_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${RTMESH_SANITIZE})
endif()

add_subdirectory(third_party)
add_subdirectory(rt_mesh)
add_subdirectory(shaders)
add_subdirectory(engine)
if(RTMESH_BUILD_SAMPLES)
  add_subdirectory(samples)
endif()
if(RTMESH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
