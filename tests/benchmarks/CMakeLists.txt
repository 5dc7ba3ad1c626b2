# Benchmarks: their own executables, never run by ctest (docs/DESIGN.md, Tests).
find_package(benchmark REQUIRED)

# regular_bench: weights (paper LP, margin LP, Maxwell–Cremona lifting), CGAL
# reconstruction and validation on uniform Tutte disks of 1k/10k/100k vertices
# (and mountain.obj of tests/data/meshes).
add_executable(regular_bench regular_bench.cpp)
target_link_libraries(regular_bench PRIVATE rtmesh::rt_mesh rtmesh::cgal benchmark::benchmark rtmesh_warnings)
target_compile_definitions(regular_bench PRIVATE RTMESH_DATA_DIR="${RTMESH_DATA_DIR}")

# bake_bench: time per bake stage and vertices per second (armadillo, dragon_res2).
add_executable(bake_bench bake_bench.cpp)
target_link_libraries(bake_bench PRIVATE rtmesh::rt_mesh rtmesh::cgal benchmark::benchmark rtmesh_warnings)
target_compile_definitions(bake_bench PRIVATE RTMESH_DATA_DIR="${RTMESH_DATA_DIR}")

# lod_bench: LOD by rebuild (greedy and curvature keys) vs meshopt_simplify at
# equal triangle counts: Hausdorff (CGAL PMP, rtmesh::cgal mesh_metrics) and RMS
# distance to the input, worst ratios, bake cost; time per level.
find_package(meshoptimizer QUIET)
if(TARGET meshoptimizer::meshoptimizer)
  add_executable(lod_bench lod_bench.cpp)
  target_link_libraries(lod_bench PRIVATE rtmesh::rt_mesh rtmesh::cgal benchmark::benchmark meshoptimizer::meshoptimizer
                                          rtmesh_warnings)
  target_compile_definitions(lod_bench PRIVATE RTMESH_DATA_DIR="${RTMESH_DATA_DIR}"
                                              RTMESH_MESHOPT_JS="${CMAKE_CURRENT_SOURCE_DIR}/meshopt_js/simplify.mjs")
  # lod_attr_bench: uv and normal error of RT levels (positions-only and
  # attribute-aware removal order) vs meshopt_simplify and, with --meshopt-js,
  # meshoptimizer 1.3.0's simplifyWithAttributes on textured glTF (issue 26).
  add_executable(lod_attr_bench lod_attr_bench.cpp)
  target_link_libraries(lod_attr_bench PRIVATE rtmesh::rt_mesh rtmesh::cgal meshoptimizer::meshoptimizer rtmesh_warnings)
  target_compile_definitions(lod_attr_bench PRIVATE RTMESH_DATA_DIR="${RTMESH_DATA_DIR}"
    RTMESH_MESHOPT_JS_ATTR="${CMAKE_CURRENT_SOURCE_DIR}/meshopt_js/simplify_attributes.mjs")
  # scene_bench: a scene of many instances drawn at full detail, with RT
  # screen-space LOD (the engine's RtLodCache) and with a meshopt LOD chain (issue 27).
  # The walkthrough's scene file, node placement, camera spline and three LOD
  # modes (lod_scene.cpp) are compiled in.
  set(_wt ${PROJECT_SOURCE_DIR}/samples/walkthrough)
  add_executable(scene_bench scene_bench.cpp ${_wt}/scene.cpp ${_wt}/placement.cpp ${_wt}/camera.cpp
                             ${_wt}/lod_scene.cpp)
  target_include_directories(scene_bench PRIVATE ${_wt})
  target_compile_definitions(scene_bench PRIVATE RTMESH_WALKTHROUGH_MESHOPT=1)
  target_link_libraries(scene_bench PRIVATE rtmesh::engine meshoptimizer::meshoptimizer nlohmann_json::nlohmann_json
                                            rtmesh_warnings)
else()
  message(STATUS "meshoptimizer not found: lod_bench not built")
endif()

# engine_bench: RT mesh instance vs static indexed draw (frame time ratio) and
# frames from a selection change until shown, on the headless device. Pass
# baked assets: engine_bench armadillo.gltf dragon.gltf
add_executable(engine_bench engine_bench.cpp)
target_link_libraries(engine_bench PRIVATE rtmesh::engine rtmesh_warnings)

# morph_bench: morph connectivity rebuild time per t for the committed pairs,
# with a same-size CGAL regular triangulation as baseline in the same run.
add_executable(morph_bench morph_bench.cpp)
target_link_libraries(morph_bench PRIVATE rtmesh::rt_mesh rtmesh::cgal benchmark::benchmark rtmesh_warnings)
target_compile_definitions(morph_bench PRIVATE RTMESH_DATA_DIR="${RTMESH_DATA_DIR}"
  RTMESH_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")

# rebuild_bench: LOD rebuild on one baked primitive (--rtm_asset=FILE, default
# armadillo baked in-process): full detail on 1 and N threads, fresh levels, an
# incremental 1 % step, and a CGAL one-shot of as many points (issue 14).
add_executable(rebuild_bench rebuild_bench.cpp)
target_link_libraries(rebuild_bench PRIVATE rtmesh::rt_mesh rtmesh::cgal benchmark::benchmark rtmesh_warnings)
target_compile_definitions(rebuild_bench PRIVATE RTMESH_DATA_DIR="${RTMESH_DATA_DIR}")

# morph_quality: per t triangles, hidden points, self-intersecting faces (CGAL
# PMP via rtmesh::cgal), the ends against the inputs (issue 25). Outside CI.
add_executable(morph_quality morph_quality.cpp)
target_link_libraries(morph_quality PRIVATE rtmesh::rt_mesh rtmesh::cgal nlohmann_json::nlohmann_json rtmesh_warnings)

# morph_truth: the morph's correspondence against a ground truth (a mesh onto
# its own deformed isotropic remesh; issue 25). Outside CI.
add_executable(morph_truth morph_truth.cpp)
target_link_libraries(morph_truth PRIVATE rtmesh::rt_mesh rtmesh::cgal nlohmann_json::nlohmann_json rtmesh_warnings)
