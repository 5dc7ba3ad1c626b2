# rt_mesh: the geometry library in four parts (docs/DESIGN.md "Parts"), one
# static library each, dependencies one way:
#
#   core  <-  asset  <-  runtime  <-  bake
#   (core/weights is core's second target: the LP and the lifting, so that a
#    program that only renders links neither CLP nor Eigen)
#
# No part includes Vulkan or GLFW. CGAL, CLP, Eigen, OpenSubdiv and tinygltf
# are private dependencies, each confined to the translation units named below
# (checked by the ctest include_rules).

function(rtmesh_part name export_name)
  add_library(${name} STATIC ${ARGN})
  add_library(rtmesh::${export_name} ALIAS ${name})
  target_include_directories(${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:include>)
  target_compile_features(${name} PUBLIC cxx_std_20)
  target_link_libraries(${name} PRIVATE rtmesh_warnings)
  set_target_properties(${name} PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME ${export_name})
endfunction()

# core: math, mesh, topology, triangulations, the exact predicates and the
# runtime's dynamic regular triangulation — all written here, permissive: no
# third-party library.
rtmesh_part(rtmesh_core core
  src/core/mesh.cpp
  src/core/topology.cpp
  src/core/triangulation.cpp
  src/core/predicates.cpp
  src/core/regular.cpp
  src/core/regular_check.cpp
  src/core/regular_fill.cpp
  src/core/regular_move.cpp
  src/core/face_grid.cpp
  src/core/self_intersection.cpp)
target_link_libraries(rtmesh_core PUBLIC Threads::Threads)
# Expansion arithmetic needs every rounding as written: no fused multiply-adds.
set_source_files_properties(src/core/predicates.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")

# cgal: CGAL's Regular_triangulation_2 and exact kernel (GPL-3.0-or-later) as
# the tests' oracle and the benchmarks' baseline. Linked by tests, benchmarks
# and the CLI only; never by core, asset, runtime, bake or the engine.
rtmesh_part(rtmesh_cgal cgal
  src/cgal/regular_cgal.cpp
  src/cgal/mesh_metrics.cpp)
target_link_libraries(rtmesh_cgal PUBLIC rtmesh_core PRIVATE CGAL::CGAL)

# core/weights: weights that make a triangulation regular — the paper's LP
# (CLP: lp_clp.cpp only) and the closed-form lifting (Eigen: lift.cpp).
rtmesh_part(rtmesh_weights weights
  src/core/weights/weights.cpp
  src/core/weights/lift.cpp
  src/core/weights/lp_clp.cpp)
target_link_libraries(rtmesh_weights PUBLIC rtmesh_core PRIVATE Eigen3::Eigen rtmesh::clp)

# asset: the plain data model and its I/O (tinygltf: src/asset/gltf_*.cpp
# through gltf_internal.h; nlohmann_json for the JSON inputs and extras).
rtmesh_part(rtmesh_asset asset
  src/asset/baked.cpp
  src/asset/morph.cpp
  src/asset/scene.cpp
  src/asset/file_io.cpp
  src/asset/obj.cpp
  src/asset/json.cpp
  src/asset/gltf_sandbox.cpp
  src/asset/gltf_parse.cpp
  src/asset/gltf_accessors.cpp
  src/asset/gltf_read.cpp
  src/asset/gltf_scene.cpp
  src/asset/gltf_morph.cpp
  src/asset/gltf_write.cpp)
target_link_libraries(rtmesh_asset PUBLIC rtmesh_core PRIVATE TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json)

# runtime: selection, kept sets, keys, the rebuilders (LOD and morph), index
# assembly. Needs core and the asset data model only.
rtmesh_part(rtmesh_runtime runtime
  src/runtime/keys.cpp
  src/runtime/kept.cpp
  src/runtime/diagonal_guard.cpp
  src/runtime/rebuilder.cpp
  src/runtime/primitive_rebuilder.cpp
  src/runtime/morph_eval.cpp
  src/runtime/indices.cpp
  src/runtime/executor.cpp
  src/runtime/scheduler.cpp
  src/runtime/verify.cpp
  src/runtime/vertex_data.cpp)
target_link_libraries(rtmesh_runtime PUBLIC rtmesh_asset rtmesh_core)

# bake: charts, parameterization (Eigen), LOD keys and the greedy removal order, Loop subdivision
# (OpenSubdiv: subdiv.cpp only), the morph bake (Eigen), bake_primitive().
rtmesh_part(rtmesh_bake bake
  src/bake/charts.cpp
  src/bake/parameterize.cpp
  src/bake/bake.cpp
  src/bake/lod_keys.cpp
  src/bake/lod_error.cpp
  src/bake/subdiv.cpp
  src/bake/morph/morph_bake.cpp
  src/bake/morph/auto.cpp
  src/bake/morph/fades.cpp
  src/bake/morph/sides.cpp
  src/bake/morph/align.cpp
  src/bake/morph/layout.cpp
  src/bake/morph/handles.cpp
  src/bake/morph/genus.cpp
  src/bake/morph/tracer.cpp
  src/bake/morph/path.cpp
  src/bake/primitive.cpp)
target_link_libraries(rtmesh_bake PUBLIC rtmesh_runtime rtmesh_asset rtmesh_weights rtmesh_core PRIVATE Eigen3::Eigen)

# OpenSubdiv (Loop refinement, limit-surface curvature): only in subdiv.cpp.
# Debian's OpenSubdivConfig.cmake names static libraries it does not ship (a
# fatal error even with QUIET), so the shared library and header are found
# directly.
find_library(RTMESH_OSD_LIB osdCPU)
find_path(RTMESH_OSD_INCLUDE opensubdiv/far/topologyRefiner.h)
if(RTMESH_OSD_LIB AND RTMESH_OSD_INCLUDE)
  target_link_libraries(rtmesh_bake PRIVATE ${RTMESH_OSD_LIB})
  target_include_directories(rtmesh_bake SYSTEM PRIVATE ${RTMESH_OSD_INCLUDE})
  set_source_files_properties(src/bake/subdiv.cpp PROPERTIES COMPILE_DEFINITIONS RTMESH_HAVE_OPENSUBDIV)
else()
  message(STATUS "rt_mesh: OpenSubdiv not found, --subdiv disabled")
endif()

# Everything at once (the CLI, the tools and the geometry tests).
add_library(rt_mesh INTERFACE)
add_library(rtmesh::rt_mesh ALIAS rt_mesh)
target_link_libraries(rt_mesh INTERFACE rtmesh_bake rtmesh_runtime rtmesh_asset rtmesh_weights rtmesh_core)

# Install: each part into the rtmesh export set (top-level CMakeLists.txt
# writes rtmeshTargets.cmake and rtmeshConfig.cmake), and the public headers.
# A static library's PRIVATE dependencies stay in its link interface as
# $<LINK_ONLY:...>; rtmeshConfig.cmake finds again only what the requested
# components need.
include(GNUInstallDirs)
foreach(part core weights asset runtime bake)
  install(TARGETS rtmesh_${part} EXPORT rtmesh-${part}
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
endforeach()
install(TARGETS rt_mesh EXPORT rtmesh-bake)
install(DIRECTORY include/rt_mesh DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.h")
