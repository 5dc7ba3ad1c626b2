# embed: a host program with its own VkInstance/VkDevice that uses rtmesh as a
# library (issue 7). Two ways to build it:
#   inside the rtmesh tree (samples/CMakeLists.txt: add_subdirectory(embed)),
#     linking the targets of this build;
#   standalone against an installed rtmesh:
#     cmake -S samples/embed -B build-embed -DCMAKE_PREFIX_PATH=<prefix>
#     (ctest install_and_embed, tests/tools/install_test.sh, does exactly this)
if(CMAKE_CURRENT_SOURCE_DIR STREQUAL CMAKE_SOURCE_DIR)
  cmake_minimum_required(VERSION 3.25)
  project(rtmesh_embed LANGUAGES C CXX)
  # C++20 comes with the rtmesh targets (cxx_std_20 in their interface).
  if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
  endif()
  # A host that renders baked assets: the runtime and the engine, nothing of
  # the bake (no CLP, no OpenSubdiv, no Eigen).
  find_package(rtmesh 0.1 REQUIRED COMPONENTS runtime engine)
  message(STATUS "embed: rtmesh ${rtmesh_VERSION} from ${rtmesh_DIR}, shaders in ${rtmesh_SHADER_DIR}")
  # The installed SPIR-V (rtmeshConfig.cmake); the engine's own default is its build folder.
  set(EMBED_SHADER_DIR "${rtmesh_SHADER_DIR}")
else()
  # In the tree: the shaders this build compiles (shaders/CMakeLists.txt).
  set(EMBED_SHADER_DIR "${RTMESH_SHADER_DIR}")
endif()

if(TARGET rtmesh_sample_common)
  add_executable(embed main.cpp)
  target_link_libraries(embed PRIVATE rtmesh::engine rtmesh_sample_common)
else()
  # Standalone: the tools' argument parsing is compiled in (samples/common).
  find_package(nlohmann_json 3.10 REQUIRED)
  add_executable(embed main.cpp ${CMAKE_CURRENT_SOURCE_DIR}/../common/cli.cpp)
  target_include_directories(embed PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../common)
  target_link_libraries(embed PRIVATE rtmesh::engine nlohmann_json::nlohmann_json)
endif()
target_compile_features(embed PRIVATE cxx_std_20)
target_compile_definitions(embed PRIVATE EMBED_SHADER_DIR="${EMBED_SHADER_DIR}")
if(TARGET rtmesh_warnings)
  target_link_libraries(embed PRIVATE rtmesh_warnings)
else()
  target_compile_options(embed PRIVATE -Wall -Wextra -Wpedantic)
endif()
