# rt_mesh: the geometry library. No Vulkan, no GLFW. CGAL, CLP and Eigen are
# private dependencies, each confined to a few translation units.
add_library(rt_mesh
  src/triangulation.cpp
  src/compare.cpp
  src/weights.cpp
  src/lift.cpp
  src/lp_clp.cpp
  src/regular_cgal.cpp
  src/mesh_obj.cpp
  src/parameterize.cpp
  src/triangulation_json.cpp
  src/asset_gltf.cpp
  src/charts.cpp
  src/bake.cpp
  src/select.cpp
  src/lod.cpp
  src/lod_subdiv.cpp
  src/morph.cpp
)
add_library(rtmesh::rt_mesh ALIAS rt_mesh)
target_include_directories(rt_mesh PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_compile_features(rt_mesh PUBLIC cxx_std_20)
target_link_libraries(rt_mesh
  PRIVATE CGAL::CGAL Eigen3::Eigen rtmesh::clp nlohmann_json::nlohmann_json TinyGLTF::TinyGLTF rtmesh_warnings
  PUBLIC Threads::Threads)
set_target_properties(rt_mesh PROPERTIES POSITION_INDEPENDENT_CODE ON)

# OpenSubdiv (Loop refinement, limit-surface curvature): only in lod_subdiv.cpp.
# Debian's OpenSubdivConfig.cmake names static libraries it does not ship (a
# fatal error even with QUIET), so the shared library and header are found
# directly.
find_library(RTMESH_OSD_LIB osdCPU)
find_path(RTMESH_OSD_INCLUDE opensubdiv/far/topologyRefiner.h)
if(RTMESH_OSD_LIB AND RTMESH_OSD_INCLUDE)
  target_link_libraries(rt_mesh PRIVATE ${RTMESH_OSD_LIB})
  target_include_directories(rt_mesh SYSTEM PRIVATE ${RTMESH_OSD_INCLUDE})
  set_source_files_properties(src/lod_subdiv.cpp PROPERTIES COMPILE_DEFINITIONS RTMESH_HAVE_OPENSUBDIV)
else()
  message(STATUS "rt_mesh: OpenSubdiv not found, --subdiv disabled")
endif()

# Install (issue 7): the static library into the rtmesh export set (top-level
# CMakeLists.txt writes rtmeshTargets.cmake and rtmeshConfig.cmake) and the
# public headers. Its PRIVATE dependencies stay in the link interface of a
# static library as $<LINK_ONLY:...>; rtmeshConfig.cmake finds them again.
include(GNUInstallDirs)
install(TARGETS rt_mesh EXPORT rtmeshTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/rt_mesh DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.h")
