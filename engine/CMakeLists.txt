# engine: the Vulkan renderer (DESIGN.md "Data flow", "Runtime and threading").
# Public headers in include/engine/, one concept per source file in src/.
find_package(Vulkan REQUIRED)
find_package(glm REQUIRED)
find_package(Threads REQUIRED)
find_path(STB_INCLUDE_DIR stb/stb_image_write.h REQUIRED)  # Debian libstb-dev

add_library(rtmesh_engine STATIC
  src/context.cpp
  src/device.cpp
  src/buffer.cpp
  src/image.cpp
  src/target.cpp
  src/png.cpp
  src/pipeline.cpp
  src/mesh.cpp
  src/renderer.cpp
  src/rt_mesh_instance.cpp
)
add_library(rtmesh::engine ALIAS rtmesh_engine)
target_include_directories(rtmesh_engine PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_include_directories(rtmesh_engine SYSTEM PRIVATE ${STB_INCLUDE_DIR})
target_compile_features(rtmesh_engine PUBLIC cxx_std_20)
target_link_libraries(rtmesh_engine
  PUBLIC rtmesh::rt_mesh Vulkan::Vulkan glm::glm Threads::Threads
  PRIVATE rtmesh_warnings)
# The pipeline loads ${CMAKE_BINARY_DIR}/shaders/*.spv by default; build them first.
target_compile_definitions(rtmesh_engine PRIVATE RTMESH_SHADER_DIR="${RTMESH_SHADER_DIR}")
add_dependencies(rtmesh_engine rtmesh_shaders)
set_target_properties(rtmesh_engine PROPERTIES POSITION_INDEPENDENT_CODE ON)
