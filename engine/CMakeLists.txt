# engine: the Vulkan renderer (docs/DESIGN.md "Data flow", "Runtime and threading").
# Public headers in include/engine/, one concept per source file in src/.
find_package(Vulkan REQUIRED)
find_package(glm REQUIRED)
find_package(Threads REQUIRED)
# GLFW (Debian libglfw3-dev) for engine::Window; without it the engine still
# builds and Window::available() is false.
find_package(glfw3 3.3 QUIET)
find_path(STB_INCLUDE_DIR stb/stb_image_write.h REQUIRED)  # Debian libstb-dev

# gpu/: context, device, handles, buffers, images, barriers; render/:
# pipelines, offscreen target, renderer, meshes; present/: window and
# swapchain; rt/: RT mesh instances and their rebuild worker. The engine links
# the runtime and asset parts of rt_mesh only (no CGAL type, no CLP, no
# OpenSubdiv, no Eigen: ctest include_rules).
add_library(rtmesh_engine STATIC
  src/gpu/context.cpp
  src/gpu/device.cpp
  src/gpu/buffer.cpp
  src/gpu/image.cpp
  src/gpu/barriers.cpp
  src/render/target.cpp
  src/render/png.cpp
  src/render/pipeline.cpp
  src/render/mesh.cpp
  src/render/renderer.cpp
  src/render/materials.cpp
  src/rt/rt_mesh_instance.cpp
  src/rt/rt_lod_cache.cpp
  src/present/window.cpp
)
add_library(rtmesh::engine ALIAS rtmesh_engine)
target_include_directories(rtmesh_engine PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_include_directories(rtmesh_engine SYSTEM PRIVATE ${STB_INCLUDE_DIR})
target_compile_features(rtmesh_engine PUBLIC cxx_std_20)
target_link_libraries(rtmesh_engine
  PUBLIC rtmesh::runtime rtmesh::asset Vulkan::Vulkan glm::glm Threads::Threads
  PRIVATE rtmesh_warnings)
# The pipeline loads ${CMAKE_BINARY_DIR}/shaders/*.spv by default; build them first.
include(GNUInstallDirs)
target_compile_definitions(rtmesh_engine PRIVATE RTMESH_SHADER_DIR="${RTMESH_SHADER_DIR}"
  RTMESH_INSTALL_SHADER_DIR="${CMAKE_INSTALL_FULL_DATADIR}/rtmesh/shaders")
add_dependencies(rtmesh_engine rtmesh_shaders)
set_target_properties(rtmesh_engine PROPERTIES POSITION_INDEPENDENT_CODE ON)
if(TARGET glfw)
  target_link_libraries(rtmesh_engine PRIVATE glfw)
  target_compile_definitions(rtmesh_engine PRIVATE RTMESH_HAVE_GLFW=1)
  message(STATUS "engine: GLFW ${glfw3_VERSION} found, engine::Window enabled")
else()
  message(STATUS "engine: GLFW not found, engine::Window::available() is always false")
endif()

# Install (issue 7): the static library as rtmesh::engine in the rtmesh export
# set, the public headers, and the compiled SPIR-V in share/rtmesh/shaders.
# default_shader_dir() stays the build folder (compiled in); an installed
# consumer passes rtmesh_SHADER_DIR (set by rtmeshConfig.cmake) as
# RendererOptions::shader_dir, as samples/embed does.
include(GNUInstallDirs)
set_target_properties(rtmesh_engine PROPERTIES EXPORT_NAME engine)
install(TARGETS rtmesh_engine EXPORT rtmesh-engine
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/engine DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.h")
install(DIRECTORY ${RTMESH_SHADER_DIR}/ DESTINATION ${CMAKE_INSTALL_DATADIR}/rtmesh/shaders
  FILES_MATCHING PATTERN "*.spv")
